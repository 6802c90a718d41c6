"""The Python package against Gymnasium's own checker, the CLI's files and
runs, and itself (issue 27). Run by .ci/run in a fresh venv:
``pip install ./crates/onedemo-py pytest && pytest crates/onedemo-py/tests``.
``ONEDEMO_BIN`` names the CLI binary for the tests that compare with it."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import threading
import time

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import onedemo

ROOT = pathlib.Path(__file__).resolve().parents[3]
DEMOS = ROOT / "assets" / "demos"
BIN = os.environ.get("ONEDEMO_BIN")


@pytest.mark.parametrize("env_id", onedemo.env_ids())
def test_gymnasiums_checker_passes_on_every_env(env_id):
    # Gymnasium's own conformance suite, rendering included.
    check_env(onedemo.make(env_id, render_mode="rgb_array"), skip_render_check=False)
    check_env(gymnasium.make(onedemo.gym_id(env_id)).unwrapped)


def test_gymnasium_make_resets_and_renders():
    env = gymnasium.make("onedemo/PointMultiGoal-v1", render_mode="rgb_array")
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    assert info["task"]["kind"] == "goal" and info["seed"] == 0
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10, "not a blank frame"
    obs2, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert set(info["reward_parts"]) == {"distance"}
    assert not np.array_equal(env.render(), frame), "the picture follows the state"


@pytest.mark.parametrize("env_id", ["point-multi-goal", "point-chase", "cylinder", "pendulum"])
def test_a_cli_recorded_demo_replays_bit_for_bit(env_id):
    demo = onedemo.load_demo(DEMOS / env_id / "demo_000.json")
    env = onedemo.make(env_id)
    obs, _ = env.reset(seed=demo["meta"]["seed"], options={"task": demo["task"]})
    seen = [obs]
    for a in demo["actions"]:
        obs, reward, terminated, truncated, _ = env.step(a)
        seen.append(obs)
    assert np.array_equal(np.stack(seen), demo["observations"]), "same seed and actions, same observations"
    assert terminated == demo["terminated"] and truncated == demo["truncated"]


def test_infos_are_fresh_dicts_and_the_env_clock_counts_only_the_env():
    env = onedemo.make("point-multi-goal")
    _, info0 = env.reset(seed=3, options={"task": 2})
    _, _, _, _, info1 = env.step(env.action_space.sample())
    _, _, _, _, info2 = env.step(env.action_space.sample())
    assert info0["task"] == info1["task"] == info2["task"] == {"kind": "goal", "index": 2}
    # Gymnasium forbids infos sharing objects: changing one changes no other.
    info1["task"]["index"] = 0
    info1["reward_parts"]["distance"] = 1e9
    assert info2["task"]["index"] == 2 and info0["task"]["index"] == 2
    assert info2["reward_parts"]["distance"] != 1e9
    raw = env.unwrapped._raw
    before = raw.env_seconds()
    start = time.thread_time()
    for _ in range(150):
        env.step(env.action_space.sample())
    spent = time.thread_time() - start
    inside = raw.env_seconds() - before
    assert 0.0 < inside <= spent + 1e-3, (inside, spent)


def test_seeded_resets_repeat_and_unseeded_ones_continue():
    env = onedemo.make("point-multi-goal")
    a, _ = env.reset(seed=5)
    b, _ = env.reset()
    c, _ = env.reset(seed=5)
    d, _ = env.reset()
    assert np.array_equal(a, c) and np.array_equal(b, d) and not np.array_equal(a, b)


def test_a_nan_action_is_a_value_error_and_changes_nothing():
    env, twin = onedemo.make("point-multi-goal"), onedemo.make("point-multi-goal")
    env.reset(seed=1)
    twin.reset(seed=1)
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([np.nan, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match="expects 2"):
        env.step(np.zeros(3, dtype=np.float32))
    a = np.array([0.3, -0.2], dtype=np.float32)
    assert np.array_equal(env.step(a)[0], twin.step(a)[0])
    with pytest.raises(ValueError, match="unknown env"):
        onedemo.make("no-such-env")
    with pytest.raises(ValueError, match="no task"):
        env.reset(seed=0, options={"task": 9})


def test_any_array_like_action_steps_as_its_float32_vector():
    envs = [onedemo.make("point-multi-goal") for _ in range(5)]
    for e in envs:
        e.reset(seed=4, options={"task": 1})
    a = np.array([0.3, -0.7], dtype=np.float32)
    given = [a, [0.3, -0.7], a.astype(np.float64), a.reshape(1, 2), np.stack([a, a], axis=1)[:, 0]]
    # The last one is a strided view (not contiguous): it takes numpy's path.
    outs = [e.step(x) for e, x in zip(envs, given)]
    for o in outs[1:]:
        assert np.array_equal(o[0], outs[0][0]) and o[1:4] == outs[0][1:4]
    with pytest.raises((ValueError, TypeError)):
        envs[0].step("left")
    with pytest.raises(ValueError, match="expects 2"):
        envs[0].step([[0.1, 0.2], [0.3, 0.4]])


def test_a_step_is_the_native_method_unless_a_subclass_overrides_it():
    env = onedemo.make("point-multi-goal")
    assert env.step == env.unwrapped._raw.step

    class Doubled(onedemo.OnedemoEnv):
        def step(self, action):
            return super().step(np.asarray(action, dtype=np.float32) * 2)

    sub, plain = Doubled("point-multi-goal"), onedemo.make("point-multi-goal")
    sub.reset(seed=2)
    plain.reset(seed=2)
    assert sub.step.__func__ is Doubled.step
    assert np.array_equal(sub.step([0.1, 0.2])[0], plain.step([0.2, 0.4])[0])


def _random_actions(n, act_dim, steps, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, size=(steps, n, act_dim)).astype(np.float32)


def test_make_vec_equals_n_independent_envs_with_next_step_autoreset():
    n, env_id = 4, "point-multi-goal"
    vec = onedemo.make_vec(env_id, n)
    sync = gymnasium.vector.SyncVectorEnv([lambda: onedemo.make(env_id) for _ in range(n)])
    assert sync.metadata["autoreset_mode"] == vec.metadata["autoreset_mode"]
    o1, _ = vec.reset(seed=10)
    o2, _ = sync.reset(seed=10)
    assert np.array_equal(o1, o2)
    horizon = vec.env_spec["horizon"]
    ended = 0
    for t, actions in enumerate(_random_actions(n, 2, 2 * horizon + 5)):
        r1 = vec.step(actions)
        r2 = sync.step(actions)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y), f"step {t}"
        ended += int(r1[3].any())
        if t == horizon:  # the step after the truncation: every copy reset
            assert not r1[2].any() and not r1[3].any() and (r1[1] == 0).all()
    assert ended == 2, "each copy truncated at T, twice"


@pytest.mark.parametrize("env_id", [i for i in ("point-multi-goal", "hopper") if i in onedemo.env_ids()])
def test_make_vec_in_parallel_equals_it_on_one_thread(env_id):
    n = 6
    par = onedemo.make_vec(env_id, n, parallel=True)
    seq = onedemo.make_vec(env_id, n, parallel=False)
    auto = onedemo.make_vec(env_id, n)
    assert par.parallel and not seq.parallel
    for v in (par, seq, auto):
        v.reset(seed=3)
    d = par.single_action_space.shape[0]
    ended = 0
    for t, actions in enumerate(_random_actions(n, d, 300, seed=1)):
        rp, rs, ra = par.step(actions), seq.step(actions), auto.step(actions)
        for x, y, z in zip(rp[:4], rs[:4], ra[:4]):
            assert np.array_equal(x, y) and np.array_equal(x, z), f"step {t}"
        ended += int(rp[2].sum() + rp[3].sum())
    assert ended > 0 or env_id == "point-multi-goal"
    # Bad input steps no copy, whichever schedule.
    bad = _random_actions(n, d, 1, seed=2)[0]
    bad[n - 1, 0] = np.nan
    for v in (par, seq):
        with pytest.raises(ValueError, match="copy 5.*no copy was stepped"):
            v.step(bad)
    good = _random_actions(n, d, 1, seed=3)[0]
    assert np.array_equal(par.step(good)[0], seq.step(good)[0])


def test_demo_round_trip_is_exact_and_malformed_files_are_refused(tmp_path):
    demo = onedemo.load_demo(DEMOS / "point-multi-goal" / "demo_002.json")
    onedemo.save_demo(demo, tmp_path / "again.json")
    back = onedemo.load_demo(tmp_path / "again.json")
    assert back["meta"] == demo["meta"] and back["task"] == demo["task"]
    for k in ("observations", "actions", "rewards"):
        assert back[k].dtype == np.float32 and np.array_equal(back[k], demo[k]), k
    bad = dict(demo, actions=demo["actions"][:-1])
    with pytest.raises(ValueError):
        onedemo.save_demo(bad, tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    (tmp_path / "broken.json").write_text('{"meta": 3}')
    with pytest.raises(ValueError, match="broken.json"):
        onedemo.load_demo(tmp_path / "broken.json")
    with pytest.raises(OSError):
        onedemo.load_demo(tmp_path / "missing.json")


def test_minari_round_trip_is_exact(tmp_path, monkeypatch):
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    src = DEMOS / "point-multi-goal"
    onedemo.to_minari(src, "onedemo/point-multi-goal/expert-v0")
    back = onedemo.from_minari("onedemo/point-multi-goal/expert-v0")
    files = sorted(p for p in os.listdir(src) if p.startswith("demo_"))
    assert len(back) == len(files)
    for f, b in zip(files, back):
        d = onedemo.load_demo(src / f)
        assert b["meta"] == d["meta"] and b["task"] == d["task"]
        for k in ("observations", "actions", "rewards"):
            assert np.array_equal(b[k], d[k]), (f, k)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A run made by `onedemo train --iterations 2` (tiny settings), shared by the tests below."""
    if BIN is None:
        pytest.skip("ONEDEMO_BIN names the CLI binary")
    run_dir = tmp_path_factory.mktemp("tiny") / "run"
    tiny = ["--set", "loop.trajectories_per_iteration=2", "--set", "loop.imitation_steps=2",
            "--set", "baselines.bc_steps=5", "--set", "eval_every=1", "--set", "keep_best=true"]
    subprocess.run([BIN, "train", "--iterations", "2", "--out", str(run_dir), *tiny], check=True,
                   capture_output=True)
    return run_dir


def test_the_best_checkpoint_loads_and_scores_as_onedemo_eval_best(tiny_run, tmp_path):
    out = subprocess.run([BIN, "eval", "--run", str(tiny_run), "--best"], check=True,
                         capture_output=True, text=True).stdout
    cli = [float(x) for x in re.findall(r"  demo +\d+ task .* seed \d+: (-?[\d.]+)", out)]
    it = int(re.search(r"best checkpoint after (\d+) iterations", out).group(1))
    best = onedemo.Run.load(tiny_run, best=True)
    assert best.iterations == it
    assert [f"{x:.4f}" for x in best.evaluate()["per_demo"]] == [f"{x:.4f}" for x in cli]
    # A run that kept no best: refused, naming the key.
    plain = tmp_path / "plain"
    shutil.copytree(tiny_run, plain, ignore=shutil.ignore_patterns("best", ".lock"))
    with pytest.raises(OSError, match="keep_best"):
        onedemo.Run.load(plain, best=True)


def test_a_run_from_python_scores_as_onedemo_eval(tiny_run, tmp_path):
    run_dir = tiny_run
    out = subprocess.run([BIN, "eval", "--run", str(run_dir)], check=True, capture_output=True,
                         text=True).stdout
    cli = [float(x) for x in re.findall(r"  demo +\d+ task .* seed \d+: (-?[\d.]+)", out)]
    run = onedemo.Run.load(run_dir)
    assert run.iterations == 2
    ours = run.evaluate()
    assert len(cli) == len(ours["per_demo"]) > 0
    assert [f"{x:.4f}" for x in ours["per_demo"]] == [f"{x:.4f}" for x in cli]
    # imitate equals `onedemo imitate`.
    demo = DEMOS / "point-multi-goal" / "demo_001.json"
    out = subprocess.run([BIN, "imitate", "--run", str(run_dir), "--demo", str(demo), "--episodes", "3",
                          "--seed", "4"], check=True, capture_output=True, text=True).stdout
    cli = [float(x) for x in re.findall(r"episode seed \d+: final_reward (-?[\d.]+)", out)]
    assert [f"{x:.4f}" for x in run.imitate(demo, episodes=3, seed=4)] == [f"{x:.4f}" for x in cli]
    # encode and act: a posterior of the encoder's size, an action in [-1, 1].
    d = onedemo.load_demo(demo)
    mu, var = run.encode(d["observations"], d["actions"])
    assert mu.shape == var.shape and (var > 0).all()
    a = run.act(d["observations"][0], mu)
    assert a.shape == (2,) and (np.abs(a) <= 1).all()
    with pytest.raises(ValueError, match="latent"):
        run.act(d["observations"][0], np.zeros(mu.shape[0] + 1))
    with pytest.raises(OSError):
        onedemo.Run.load(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="nowhere.json"):
        run.imitate(tmp_path / "nowhere.json")


def test_a_run_imitates_from_any_thread_without_holding_the_gil(tiny_run):
    # The run lives on a thread of its own: a Run loaded here works from another Python
    # thread, and while its imitate runs this thread keeps running Python (with the GIL
    # held through the call, this loop would stall for the whole call).
    run = onedemo.Run.load(tiny_run)
    demo = DEMOS / "point-multi-goal" / "demo_001.json"
    episodes = 100
    out = {}

    def work():
        start = time.perf_counter()
        out["scores"] = run.imitate(demo, episodes=episodes, seed=4)
        out["took"] = time.perf_counter() - start

    worker = threading.Thread(target=work)
    stamps = [time.perf_counter()]
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    assert len(out["scores"]) == episodes
    assert out["scores"] == run.imitate(demo, episodes=episodes, seed=4)
    assert out["took"] > 0.1, "too short a call to tell"
    assert max(np.diff(stamps)) < out["took"] / 2, (max(np.diff(stamps)), out["took"])


@pytest.mark.skipif(BIN is None, reason="ONEDEMO_BIN names the CLI binary")
def test_python_frames_are_the_clis_frames(tmp_path):
    # Issue 30, item 4: render_mode="rgb_array" returns the frames `onedemo rollout
    # --strip 1` draws (the same Env::render); the strip's label band aside, equal pixels.
    Image = pytest.importorskip("PIL.Image")
    subprocess.run([BIN, "rollout", "--env", "point-multi-goal", "--episodes", "1", "--seed", "3",
                    "--strip", "1", "--video", str(tmp_path / "v.gif")], check=True, capture_output=True)
    cell = np.asarray(Image.open(tmp_path / "v_strip.png").convert("RGB"))
    env = onedemo.make("point-multi-goal", render_mode="rgb_array")
    env.reset(seed=3)
    frame = env.render()
    assert cell.shape == frame.shape == (240, 320, 3)
    assert np.array_equal(cell[40:], frame[40:])
    vec = onedemo.make_vec("point-multi-goal", 2, render_mode="rgb_array")
    vec.reset(seed=3)
    assert np.array_equal(vec.render()[0], frame)
