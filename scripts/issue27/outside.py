"""Issue 27: hopper's (or any env's) Python time outside the Rust env, 30 × 5 000 steps, one
build: `PYTHONPATH=DIR python scripts/issue27/outside.py hopper [label]` (run alternately per build)."""
import time, numpy as np, onedemo, sys, statistics
from onedemo import _onedemo
def loop(env, raw, acts):
    inside = raw.env_seconds()
    env.reset(seed=0)
    step = env.step
    t = time.thread_time()
    for a in acts:
        _, _, term, trunc, _ = step(a)
        if term or trunc:
            env.reset()
    el = time.thread_time() - t
    return (el - (raw.env_seconds()-inside))/len(acts)
env_id = sys.argv[1]
env = onedemo.make(env_id); raw = env._raw
n = 5000
t = np.arange(n)[:, None]; k = np.arange(env.action_space.shape[0])[None, :]
acts = list(((((t * 7 + k * 13) % 21) - 10) / 10.0).astype(np.float32))
v = [loop(env, raw, acts) for _ in range(30)]
print(env_id, sys.path[0] if len(sys.argv) < 3 else sys.argv[2], "outside µs median %.2f IQR %.2f-%.2f" % (statistics.median(v)*1e6, *[x*1e6 for x in statistics.quantiles(v, n=4)[::2]]))
