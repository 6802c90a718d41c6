//! Markdown tables: one writer behind every table the project prints or
//! writes (run summaries, `onedemo eval`, experiment results and
//! diagnostics). The first column is left-aligned, the others right-aligned
//! (numbers).

use crate::run::References;

/// A Markdown table with `header` and `rows` (each as long as the header).
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
    let mut s = line(&header.iter().map(|h| h.to_string()).collect::<Vec<_>>());
    let rule: Vec<String> = (0..header.len())
        .map(|i| if i == 0 { "---".into() } else { "---:".into() })
        .collect();
    s.push_str(&line(&rule));
    for r in rows {
        s.push_str(&line(r));
    }
    s
}

/// The score table of evaluation.md: each agent's raw score (4 decimals)
/// and its normalisation against `refs` (3 decimals).
pub fn score_table(refs: &References, scores: &[(&str, f64)]) -> String {
    let rows: Vec<Vec<String>> = scores
        .iter()
        .map(|(name, v)| {
            vec![
                name.to_string(),
                format!("{v:.4}"),
                format!("{:.3}", refs.normalise(*v)),
            ]
        })
        .collect();
    markdown_table(&["agent", "score", "normalised"], &rows)
}

/// The baselines' rows of a score table: expert, random, BC (1 demo).
pub fn reference_scores(refs: &References) -> [(&'static str, f64); 3] {
    [
        ("expert", refs.expert.mean),
        ("random", refs.random.mean),
        ("BC (1 demo)", refs.bc.mean),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_have_a_rule_and_right_aligned_numbers() {
        let t = markdown_table(&["agent", "score"], &[vec!["a".into(), "1.0".into()]]);
        assert_eq!(t, "| agent | score |\n| --- | ---: |\n| a | 1.0 |\n");
    }
}
