//! Integration tests live in `tests/`; this library only gives them shared helpers.
