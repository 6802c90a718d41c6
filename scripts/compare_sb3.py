"""Side-by-side speed of SAC and of the trajectory encoder against the Python
reference stack (issue 13): one invocation, the same machine, one thread each.

1. SAC with the paper's Table 1 settings on Hopper for the same number of env
   steps: Stable-Baselines3 on Gymnasium's Hopper-v4, then `onedemo rl --env
   hopper` on each engine (`sac.engine = "burn"` and `"fused"`); prints env
   steps/s and the ratios.
2. The Gaussian-factor encoder (Eqs. 3-5: a 3 x 32 ReLU MLP on (s, a) =
   12 + 2 inputs, softplus variances, the masked precision-weighted product)
   at the criterion bench's shapes (T = 200, batch 20 and 250) in PyTorch,
   forward and forward+backward of `mean.sum() + log(var).sum()`, printed
   next to our bench's medians for burn and the fused encoder
   (target/criterion, from `cargo bench -p onedemo-nn --bench nn --
   encoder_T200`) when they exist.

Optional reference, never run in CI (PyPI's torch is a multi-GB build):
    python3 -m venv /tmp/sb3venv
    /tmp/sb3venv/bin/pip install torch stable-baselines3 "gymnasium[mujoco]"
    cargo build --release -p onedemo-cli --features mujoco
    /tmp/sb3venv/bin/python scripts/compare_sb3.py [--steps 5000]
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

ROOT = pathlib.Path(__file__).resolve().parent.parent

# One thread everywhere: set before torch/numpy start their pools.
for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ[var] = "1"

import torch  # noqa: E402

torch.set_num_threads(1)


def sb3_sac(steps, random_steps, seed):
    """Env steps/s of SB3 SAC (Table 1 settings) on Hopper-v4, learn() only."""
    warnings.filterwarnings("ignore")
    import gymnasium as gym
    from stable_baselines3 import SAC

    env = gym.make("Hopper-v4")
    model = SAC(
        "MlpPolicy",
        env,
        learning_rate=3e-4,
        buffer_size=50_000,
        learning_starts=random_steps,
        batch_size=64,
        tau=0.005,
        gamma=0.995,
        train_freq=1,
        gradient_steps=1,
        ent_coef="auto",
        policy_kwargs=dict(net_arch=[64, 64, 64]),
        device="cpu",
        seed=seed,
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - t0)


def onedemo_rl(binary, steps, random_steps, engine, seed):
    """Env steps/s of `onedemo rl --env hopper`, whole process (start-up,
    one 1-episode evaluation and the output files included)."""
    with tempfile.TemporaryDirectory() as tmp:
        sac = pathlib.Path(tmp) / "sac.toml"
        sac.write_text(f'engine = "{engine}"\nrandom_steps = {random_steps}\n')
        cmd = [
            str(binary), "rl", "--env", "hopper", "--steps", str(steps),
            "--eval-every", str(steps), "--eval-episodes", "1",
            "--seed", str(seed), "--sac", str(sac), "--out", str(pathlib.Path(tmp) / "run"),
        ]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return steps / (time.perf_counter() - t0)


class Encoder(torch.nn.Module):
    def __init__(self, inputs=14, hidden=32, layers=3, latent=16):
        super().__init__()
        dims = [inputs] + [hidden] * layers
        blocks = []
        for a, b in zip(dims, dims[1:]):
            blocks += [torch.nn.Linear(a, b), torch.nn.ReLU()]
        blocks.append(torch.nn.Linear(hidden, 2 * latent))
        self.net = torch.nn.Sequential(*blocks)
        self.latent = latent

    def forward(self, steps, mask):
        out = self.net(steps)
        mean, raw = out[..., : self.latent], out[..., self.latent :]
        var = torch.nn.functional.softplus(raw).clamp(1e-6, 1e6)
        precision = mask.unsqueeze(2) / var
        total = precision.sum(1)
        weighted = (mean * precision).sum(1)
        post_var = 1.0 / total
        return weighted * post_var, post_var


def median_ms(fn, repeats):
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def ours_ms(name, batch, engine="flex"):
    """Our criterion median (ms) for engine "flex" (burn) or "fused", if benched."""
    est = ROOT / "target/criterion/encoder_T200" / f"{engine}_{name}" / str(batch) / "new/estimates.json"
    if not est.exists():
        est = ROOT / "target/criterion/encoder_T200" / engine / name / str(batch) / "new/estimates.json"
    if not est.exists():
        return None
    return json.loads(est.read_text())["median"]["point_estimate"] / 1e6


def encoder_rows(repeats):
    enc = Encoder()
    rows = []
    for batch in (20, 250):
        steps = torch.full((batch, 200, 14), 0.1)
        mask = torch.ones(batch, 200)

        def fwd():
            with torch.no_grad():
                enc(steps, mask)

        def fwd_bwd():
            enc.zero_grad()
            mean, var = enc(steps, mask)
            (mean.sum() + var.log().sum()).backward()

        for name, fn in (("forward", fwd), ("forward_backward", fwd_bwd)):
            rows.append((name, batch, median_ms(fn, repeats),
                         ours_ms(name, batch), ours_ms(name, batch, "fused")))
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=5000, help="env steps per SAC run (default 5000)")
    p.add_argument("--random-steps", type=int, default=200, help="uniform-random warm-up steps (Table 1: 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--binary", default=str(ROOT / "target/release/onedemo"),
                   help="the onedemo binary, built with --features mujoco")
    p.add_argument("--repeats", type=int, default=20, help="encoder timing repeats (median)")
    p.add_argument("--skip-sac", action="store_true", help="only the encoder comparison")
    a = p.parse_args()
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread; {a.steps} env steps "
          f"after {a.random_steps} random ones, seed {a.seed}")
    if not a.skip_sac:
        sb3 = sb3_sac(a.steps, a.random_steps, a.seed)
        print(f"SB3 SAC, Gymnasium Hopper-v4:        {sb3:8.0f} env steps/s")
        for engine in ("burn", "fused"):
            ours = onedemo_rl(a.binary, a.steps, a.random_steps, engine, a.seed)
            print(f"onedemo rl --env hopper ({engine:5}):   {ours:8.0f} env steps/s  = {ours / sb3:5.1f}x SB3")
    print("encoder, T = 200 (ms, median)        PyTorch    onedemo burn (criterion)      onedemo fused (criterion)")
    for name, batch, torch_ms, burn, fused in encoder_rows(a.repeats):
        cells = []
        for ours in (burn, fused):
            ratio = f" = {torch_ms / ours:4.2f}x PyTorch" if ours else "                "
            cells.append((f"{ours:8.2f}" if ours else "     n/a") + ratio)
        print(f"  {name:17} batch {batch:3}     {torch_ms:8.2f}   {cells[0]}   {cells[1]}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
