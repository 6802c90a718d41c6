"""onedemo from Python (issue 27).

Every env of the Rust build as a Gymnasium environment, stepped in Rust with the
GIL released::

    import gymnasium, onedemo
    env = gymnasium.make("onedemo/PointMultiGoal-v1")
    obs, info = env.reset(seed=0)

``onedemo.make(env_id)`` builds one directly (``render_mode="rgb_array"`` for
frames), ``onedemo.make_vec(env_id, n)`` a vector env stepping all copies in
Rust, ``load_demo`` / ``save_demo`` move demonstration files to and from dicts
of numpy arrays, ``Run.load(run_dir)`` opens a trained One-Demo run (encode a
trajectory, act, imitate, evaluate), and ``to_minari`` / ``from_minari``
convert demo sets to Minari datasets (``pip install onedemo[minari]``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _onedemo

__version__ = _onedemo.__version__
__all__ = [
    "OnedemoEnv",
    "OnedemoVecEnv",
    "Run",
    "env_ids",
    "from_minari",
    "gym_id",
    "load_demo",
    "make",
    "make_vec",
    "save_demo",
    "to_minari",
]

Task = Union[None, int, Dict[str, Any]]


def env_ids() -> List[str]:
    """The env ids of this build (MuJoCo ones only in a wheel built with them)."""
    return [i for i, _ in _onedemo.env_ids()]


def gym_id(env_id: str) -> str:
    """The Gymnasium id of an env: ``point-multi-goal`` → ``onedemo/PointMultiGoal-v1``
    (the version is the env spec's, bumped whenever its dynamics change)."""
    versions = dict(_onedemo.env_ids())
    if env_id not in versions:
        raise ValueError(f"unknown env `{env_id}`; known envs: {', '.join(versions)}")
    name = "".join(part.capitalize() for part in env_id.split("-"))
    return f"onedemo/{name}-v{versions[env_id]}"


def _task_json(task: Task) -> Optional[str]:
    """A task as the Rust side reads it: None, a goal index, or a dict such as
    ``{"kind": "goal", "index": 2}`` / ``{"kind": "drawn", "seed": 7}``."""
    if task is None:
        return None
    if isinstance(task, (int, np.integer)) and not isinstance(task, bool):
        return json.dumps({"kind": "goal", "index": int(task)})
    if isinstance(task, dict):
        return json.dumps(task)
    raise ValueError(f"task {task!r}: give a goal index or a dict like {{'kind': 'goal', 'index': 2}}")


def _seed_from(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class OnedemoEnv(gymnasium.Env):
    """One onedemo env as a Gymnasium environment.

    ``reset(seed=s)`` resets the Rust env with reset seed ``s`` exactly (so an
    episode matches ``onedemo rollout`` and demo files recorded with that seed),
    ``reset()`` after it continues deterministically; ``options={"task": t}``
    imposes a task (a goal index, or ``{"kind": "goal", "index": i}``), as the
    evaluation protocol does with a demo's task. ``info`` holds ``task`` and, after
    a step, ``reward_parts``. A NaN or wrongly sized action raises ``ValueError``
    and leaves the state unchanged.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(
        self,
        env_id: str,
        backend: Optional[str] = None,
        render_mode: Optional[str] = None,
        width: int = 320,
        height: int = 240,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: onedemo renders 'rgb_array' or nothing")
        self._raw = _onedemo.RawEnv(env_id, backend)
        self.env_spec = json.loads(self._raw.spec_json())
        s = self.env_spec
        self.observation_space = spaces.Box(
            low=np.asarray(s["obs_low"], dtype=np.float32),
            high=np.asarray(s["obs_high"], dtype=np.float32),
            dtype=np.float32,
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(s["act_dim"],), dtype=np.float32)
        self.render_mode = render_mode
        self._size = (int(width), int(height))
        # Real-time playback at ≤ 30 fps, as `onedemo imitate --video` (every
        # `stride`-th step).
        stride = max(1, int(np.ceil(1.0 / (30.0 * s["dt"]))))
        self.metadata = dict(self.metadata, render_fps=max(1, round(1.0 / (s["dt"] * stride))))
        self._seeded = False
        if type(self).step is OnedemoEnv.step:
            self.step = self._raw.step

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        task = _task_json((options or {}).get("task"))
        if seed is None and not self._seeded:
            seed = _seed_from(self.np_random)
        obs, info = self._raw.reset(seed, task)
        self._seeded = True
        return obs, info

    def step(self, action):
        """(obs, reward, terminated, truncated, info); ``action`` is any
        array-like of ``act_dim`` numbers. The dicts are built in Rust, fresh
        every step. An instance of this class (not of a subclass overriding
        ``step``) is given the native method itself as ``step`` (``__init__``),
        so a step costs one native call and no Python frame
        (docs/benchmarks.md); this method is what it does."""
        return self._raw.step(action)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self._raw.render(self._size[0], self._size[1])

    def frame(self, width: int = 320, height: int = 240, camera: Optional[str] = None) -> np.ndarray:
        """A frame of any size or named camera, whatever the render mode."""
        return self._raw.render(width, height, camera)


class OnedemoVecEnv(VectorEnv):
    """``num_envs`` copies of one env stepped together in Rust, with Gymnasium
    1.x's next-step autoreset: the step after a copy's episode ends resets it (its
    action ignored, reward 0, both flags False). ``reset(seed=s)`` resets copy i
    with ``s + i`` as ``SyncVectorEnv`` does, so it equals N independent
    ``OnedemoEnv`` step for step.

    ``parallel``: ``True`` steps the copies on all of rayon's threads (one
    per core), ``False`` on the calling one; ``None`` (the default) times the
    first 8 vector steps on one thread and goes parallel if a vector step
    takes ≥ 100 µs (16 hoppers do, 16 point masses do not: a hand-off to the
    threads costs microseconds). The results are the same either way, bit
    for bit. The choice does not look at other load: with every core busy
    (training beside it) parallel steps wait for the cores, and
    ``parallel=False`` is faster. A NaN or wrongly shaped action steps no copy."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        env_id: str,
        num_envs: int,
        backend: Optional[str] = None,
        render_mode=None,
        parallel: Optional[bool] = None,
    ):
        self._raw = _onedemo.RawVecEnv(env_id, num_envs, backend, parallel)
        s = json.loads(self._raw.spec_json())
        self.env_spec = s
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.single_observation_space = spaces.Box(
            low=np.asarray(s["obs_low"], dtype=np.float32),
            high=np.asarray(s["obs_high"], dtype=np.float32),
            dtype=np.float32,
        )
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(s["act_dim"],), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._seeded = False
        self._np_random = None

    def reset(self, *, seed: Optional[Union[int, Sequence[int]]] = None, options: Optional[dict] = None):
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError("onedemo's vector env takes one seed (copy i gets seed + i)")
        if seed is None and not self._seeded:
            seed = _seed_from(np.random.default_rng())
        task = _task_json((options or {}).get("task"))
        obs, tasks = self._raw.reset(None if seed is None else int(seed), task)
        self._seeded = True
        return obs, {"task": np.array([json.loads(t).get("index", -1) for t in tasks])}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float32).reshape(self.num_envs, -1)
        obs, rewards, terminated, truncated = self._raw.step(a)
        return obs, rewards, terminated, truncated, {}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return tuple(self._raw.render(i) for i in range(self.num_envs))

    @property
    def parallel(self) -> bool:
        """Whether vector steps now run the copies in parallel."""
        return self._raw.parallel()


def make(env_id: str, backend: Optional[str] = None, **options) -> OnedemoEnv:
    """``OnedemoEnv(env_id, backend, **options)``, wrapped in Gymnasium's
    TimeLimit-free form (the env truncates at its own horizon T)."""
    return OnedemoEnv(env_id, backend=backend, **options)


def make_vec(env_id: str, num_envs: int, backend: Optional[str] = None, **options) -> OnedemoVecEnv:
    """A vector env of ``num_envs`` copies stepped in Rust."""
    return OnedemoVecEnv(env_id, num_envs, backend=backend, **options)


def _register_all() -> None:
    for env_id in env_ids():
        gid = gym_id(env_id)
        if gid not in gymnasium.registry:
            gymnasium.register(
                id=gid,
                entry_point="onedemo:OnedemoEnv",
                kwargs={"env_id": env_id},
                # The env truncates at its horizon itself; no TimeLimit wrapper.
                max_episode_steps=None,
                disable_env_checker=False,
                vector_entry_point="onedemo:OnedemoVecEnv",
            )


_register_all()


# ---------------------------------------------------------------- demonstrations

def load_demo(path: Union[str, os.PathLike]) -> Dict[str, Any]:
    """A demonstration file (docs/demos.md's format) as a dict: ``meta`` (the
    provenance: env_id, env_version, backend, expert, seed, metric, score, …),
    ``observations`` (T+1, obs_dim) float32, ``actions`` (T, act_dim),
    ``rewards`` (T,), ``terminated``, ``truncated``, ``task``. A malformed file
    raises ``ValueError`` with the loader's message."""
    meta, obs, actions, rewards, terminated, truncated, task = _onedemo.load_demo(os.fspath(path))
    return {
        "meta": json.loads(meta),
        "observations": obs,
        "actions": actions,
        "rewards": rewards,
        "terminated": terminated,
        "truncated": truncated,
        "task": json.loads(task),
    }


def save_demo(demo: Dict[str, Any], path: Union[str, os.PathLike]) -> None:
    """Writes a dict as :func:`load_demo` returns it, atomically, after the
    loader's checks (sizes, finiteness, bounds, the recorded score)."""
    f32 = lambda k: np.ascontiguousarray(demo[k], dtype=np.float32)  # noqa: E731
    _onedemo.save_demo(
        os.fspath(path),
        json.dumps(demo["meta"]),
        f32("observations"),
        f32("actions"),
        f32("rewards").reshape(-1),
        bool(demo["terminated"]),
        bool(demo["truncated"]),
        json.dumps(demo.get("task") or {"kind": "empty"}),
    )


# ---------------------------------------------------------------- trained runs

class Run:
    """A trained One-Demo run (``onedemo train``'s directory), for use from Python.

    ``encode(obs, actions)`` → (μ, σ²) of E(τ) (Eq. 4), ``act(obs, z)`` →
    π(s, z)'s deterministic action, ``imitate(demo, episodes, seed)`` → the metric
    of each imitation episode (as ``onedemo imitate``), ``evaluate(demos)`` → the
    protocol's scores (as ``onedemo eval``). Observations are in the run's view
    (``spec``), which is the env's own unless the run hides task entries.

    The run lives on a native thread of its own: ``imitate`` and ``evaluate`` run
    there with the GIL released (other Python threads keep running; Ctrl-C raises
    ``KeyboardInterrupt`` within 0.1 s, the call then finishing unheard), and a
    ``Run`` may be used from any Python thread.
    """

    def __init__(self, raw):
        self._raw = raw
        self.spec = json.loads(raw.spec_json())

    @classmethod
    def load(cls, run_dir: Union[str, os.PathLike], best: bool = False) -> "Run":
        """The run's latest checkpoint, or with ``best=True`` the one it kept at its
        best evaluation (``keep_best = true``, docs/evaluation.md; ``OSError`` when
        it kept none)."""
        return cls(_onedemo.RawRun(os.fspath(run_dir), best))

    @property
    def iterations(self) -> int:
        return self._raw.iterations()

    @property
    def config_toml(self) -> str:
        return self._raw.config_toml()

    def encode(self, observations, actions) -> Tuple[np.ndarray, np.ndarray]:
        return self._raw.encode(
            np.ascontiguousarray(observations, dtype=np.float32),
            np.ascontiguousarray(actions, dtype=np.float32),
        )

    def act(self, obs, z) -> np.ndarray:
        return self._raw.act(
            np.ascontiguousarray(obs, dtype=np.float32).reshape(-1),
            np.ascontiguousarray(z, dtype=np.float32).reshape(-1),
        )

    def imitate(self, demo: Union[str, os.PathLike, Dict[str, Any]], episodes: int = 10, seed: int = 0) -> List[float]:
        if isinstance(demo, dict):
            import tempfile

            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "demo_000.json")
                save_demo(demo, path)
                return self._raw.imitate(path, episodes, seed)
        return self._raw.imitate(os.fspath(demo), episodes, seed)

    def evaluate(self, demos: int = 1) -> Dict[str, Any]:
        per_demo, one_demo, no_encoder, hindsight = self._raw.evaluate(demos)
        return {"per_demo": per_demo, "one_demo": one_demo, "no_encoder": no_encoder, "hindsight": hindsight}


# ---------------------------------------------------------------- Minari

def to_minari(demo_dir: Union[str, os.PathLike], dataset_id: str, **metadata):
    """Writes the demo set in ``demo_dir`` (``demo_*.json``) as the Minari dataset
    ``dataset_id`` (e.g. ``"onedemo/point-multi-goal/expert-v0"``); returns it.
    Observations, actions, rewards and the ending flags are the files' own
    (float32); each episode's seed, task and score travel in its ``infos``."""
    import minari
    from minari.data_collector import EpisodeBuffer

    files = sorted(p for p in os.listdir(demo_dir) if p.startswith("demo_") and p.endswith(".json"))
    if not files:
        raise ValueError(f"{demo_dir}: no demo_*.json")
    demos = [load_demo(os.path.join(demo_dir, f)) for f in files]
    env_id = demos[0]["meta"]["env_id"]
    if any(d["meta"]["env_id"] != env_id for d in demos):
        raise ValueError(f"{demo_dir}: demos of several envs")
    env = make(env_id)
    buffers = []
    for i, d in enumerate(demos):
        T = len(d["actions"])
        term = np.zeros(T, dtype=bool)
        trunc = np.zeros(T, dtype=bool)
        term[-1] = d["terminated"]
        trunc[-1] = d["truncated"]
        buffers.append(
            EpisodeBuffer(
                id=i,
                seed=int(d["meta"]["seed"]),
                observations=d["observations"],
                actions=d["actions"],
                rewards=d["rewards"],
                terminations=term,
                truncations=trunc,
                # JSON as bytes: HDF5 (Minari's storage) holds no numpy unicode.
                infos={"demo_meta": np.array([json.dumps(d["meta"]).encode()] * (T + 1)),
                       "task": np.array([json.dumps(d["task"]).encode()] * (T + 1))},
            )
        )
    return minari.create_dataset_from_buffers(
        dataset_id=dataset_id,
        buffer=buffers,
        env=gym_id(env_id),
        algorithm_name=demos[0]["meta"]["expert"],
        observation_space=env.observation_space,
        action_space=env.action_space,
        description=f"onedemo demonstrations of {env_id}",
        **metadata,
    )


def from_minari(dataset_id: str) -> List[Dict[str, Any]]:
    """The episodes of a Minari dataset written by :func:`to_minari`, as demo
    dicts (exactly the files' contents)."""
    import minari

    ds = minari.load_dataset(dataset_id)
    out = []
    for ep in ds.iterate_episodes():
        text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
        meta = json.loads(text(ep.infos["demo_meta"][0]))
        task = json.loads(text(ep.infos["task"][0]))
        out.append({
            "meta": meta,
            "observations": np.asarray(ep.observations, dtype=np.float32),
            "actions": np.asarray(ep.actions, dtype=np.float32),
            "rewards": np.asarray(ep.rewards, dtype=np.float32),
            "terminated": bool(ep.terminations[-1]),
            "truncated": bool(ep.truncations[-1]),
            "task": task,
        })
    return out
