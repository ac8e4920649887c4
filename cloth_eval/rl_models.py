"""Trained SB3 models: run folders, loading without unpickling, and the registry's model policy.

Models are loaded without unpickling (:func:`load_model`, which returns the env arguments with
the model): the entries SB3 stores with cloudpickle (policy class, spaces, schedules, episode
buffers) are rebuilt from ``config.json``, and the weights go through
``torch.load(weights_only=True)``. :func:`export_model` writes a model for inference with its model
card (:func:`model_card`: ``README.md``, the lines that load it with plain SB3). Training lives in
:mod:`cloth_eval.rl`.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from cloth_eval.envs import task_name
from cloth_eval.reports import file_sha256, write_json
from cloth_eval.rl_augment import resolve_policy_kwargs

RUN_FORMAT = "cloth_servo_suite.rl_run/1"
ALGOS = ("ppo", "sac")
REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"
"""Where :func:`model_card` looks for held-out rows (the sweeps' ``rows*.jsonl.gz``)."""


def algo_class(algo: str):
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]


def _run_dir(path: str | os.PathLike) -> Path:
    p = Path(path)
    if p.suffix != ".zip":
        return p
    return p.parent.parent if p.parent.name == "checkpoints" else p.parent


def run_config(path: str | os.PathLike) -> dict[str, Any]:
    """``config.json`` of a run folder (or of the folder holding a model .zip)."""
    cfg_path = _run_dir(path) / "config.json"
    if not cfg_path.is_file():
        raise FileNotFoundError(f"no config.json in {cfg_path.parent}: not a run folder of cloth_eval.rl.train")
    cfg = json.loads(cfg_path.read_text())
    if cfg.get("format") != RUN_FORMAT:
        raise ValueError(f"{cfg_path}: format {cfg.get('format')!r}, expected {RUN_FORMAT!r}")
    return cfg


def _model_file(path: str | os.PathLike) -> Path:
    p = Path(path)
    if p.suffix == ".zip":
        return p
    for name in ("best_model.zip", "final_model.zip"):
        if (p / name).is_file():
            return p / name
    raise FileNotFoundError(f"no best_model.zip or final_model.zip in {p}")


def _constant(value: float):
    from stable_baselines3.common.utils import ConstantSchedule

    return ConstantSchedule(float(value))


def env_arguments(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The ``gym.make`` keyword arguments of a run's env (``config.json`` ``cfg``): its
    ``env_kwargs`` with ``obs_mode`` and ``image_size`` always named (the model's observation;
    ``obs_mode="state"`` has no image size)."""
    kwargs = dict(cfg.get("env_kwargs", {}))
    if kwargs.get("obs_mode") == "state":
        return kwargs
    shape = cfg.get("model_observation_shape")
    size: Any = 128 if not shape else (shape[1] if shape[1] == shape[2] else [shape[1], shape[2]])
    return {"obs_mode": "rgb", "image_size": size, **kwargs}


@dataclass(frozen=True)
class LoadedModel:
    """A trained model with its env: ``gym.make(env_id, **env_kwargs)`` gives the observations
    it was trained on (with ``frame_stack`` > 1 stacked as SB3's ``VecFrameStack`` does)."""

    model: Any
    algo: str
    env_id: str
    env_kwargs: Mapping[str, Any]
    frame_stack: int = 1


def load_model(path: str | os.PathLike, env: Any = None, *, check: bool = True) -> LoadedModel:
    """Load a trained model of a run folder (``best_model.zip``, else ``final_model.zip``) or a
    checkpoint .zip without unpickling anything, with its env arguments (:class:`LoadedModel`);
    ``check``: the file's SHA-256 must match ``config.json`` (checkpoints are not listed and are
    not checked)."""
    import gymnasium as gym

    file = _model_file(path)
    cfg = run_config(file)
    if check and file.name in cfg.get("sha256", {}) and file_sha256(file) != cfg["sha256"][file.name]:
        raise ValueError(f"{file}: SHA-256 differs from config.json: the model file changed after training")
    cls = algo_class(cfg["algo"])
    with zipfile.ZipFile(file) as zf:
        stored = json.loads(zf.read("data").decode())
    hp = cfg["hyperparams"]
    shape = tuple(cfg["model_observation_shape"])
    obs_space = gym.spaces.Box(-np.inf, np.inf, shape, np.float32) if cfg["env_kwargs"].get("obs_mode") == "state" \
        else gym.spaces.Box(0, 255, shape, np.uint8)
    act = cfg["action_space"]
    act_space = gym.spaces.Box(np.float32(act["low"]), np.float32(act["high"]), (act["dim"],), np.float32)
    known = {
        "policy_class": cls.policy_aliases[cfg["policy"]],
        "observation_space": obs_space,
        "action_space": act_space,
        "lr_schedule": _constant(hp.get("learning_rate", 3e-4)),
        "learning_rate": float(hp.get("learning_rate", 3e-4)),
        "clip_range": _constant(hp.get("clip_range", 0.2)),
        "clip_range_vf": None if hp.get("clip_range_vf") is None else _constant(hp["clip_range_vf"]),
        "train_freq": int(hp.get("train_freq", 1)),  # SAC: SB3 turns an int into TrainFreq(n, "step")
        "ep_info_buffer": deque(maxlen=100),
        "ep_success_buffer": deque(maxlen=100),
        "policy_kwargs": resolve_policy_kwargs(hp.get("policy_kwargs")) or {},
    }
    custom = {}  # every other pickled entry (last observations, buffer classes) is left to SB3's default
    for key, item in stored.items():
        if isinstance(item, dict) and ":serialized:" in item:
            custom[key] = known.get(key)
    model = cls.load(file, env=env, device="cpu", custom_objects=custom)
    return LoadedModel(model, cfg["algo"], cfg["env_id"], MappingProxyType(env_arguments(cfg)),
                       int(cfg.get("frame_stack", 1)))


def export_model(run: str | os.PathLike, dest: str | os.PathLike) -> Path:
    """Copy run folder ``run``'s model into ``dest`` for inference: ``best_model.zip`` (else
    ``final_model.zip``) saved again without the optimizers' state (a resumed training cannot
    start from it), beside the run's ``config.json`` with that file's
    SHA-256 (and the source file's, ``source_sha256``) and ``eval.csv``. ``dest`` then loads like a
    run folder. A ``dest`` already exported from the same source file is left as it is (saving
    again would give other bytes: the zip's timestamps). Either way ``dest/README.md`` gets the
    model card (:func:`model_card`). Returns the model's path."""
    import shutil

    run, dest = _run_dir(run), Path(dest)
    source = _model_file(run)
    out = dest / "best_model.zip"
    source_sha = file_sha256(source)
    if out.is_file() and (dest / "config.json").is_file():
        done = json.loads((dest / "config.json").read_text())
        if done.get("source_sha256") == source_sha and done.get("sha256", {}).get(out.name) == file_sha256(out):
            write_model_card(dest)
            return out
    cfg = run_config(run)
    model = load_model(source).model
    for name in model._get_torch_save_params()[0]:
        if name.split(".")[-1].endswith("optimizer"):
            owner = model
            for part in name.split("."):
                owner = getattr(owner, part)
            owner.state.clear()  # Adam's moments: training state only
    dest.mkdir(parents=True, exist_ok=True)
    model.save(out)
    cfg["sha256"] = {out.name: file_sha256(out)}
    cfg["exported_from"] = source.name
    cfg["source_sha256"] = source_sha
    write_json(dest / "config.json", cfg)
    if (run / "eval.csv").is_file():
        shutil.copy2(run / "eval.csv", dest / "eval.csv")
    write_model_card(dest)
    return out


class ModelPolicy:
    """A trained SB3 model behind the registry's predict interface, with the run's frame stack: one
    stack per env index (a single observation or a batch of N envs' images), zeroed where an episode
    starts (``episode_start``, or ``start_episode``), as ``VecFrameStack`` does."""

    def __init__(self, model: Any, frame_stack: int = 1, deterministic: bool = True) -> None:
        self.model = model
        self.frame_stack = int(frame_stack)
        self.deterministic = bool(deterministic)
        self._stack: np.ndarray | None = None  # (N, H, W, C * frame_stack), newest frame last

    @classmethod
    def load(cls, path: str | os.PathLike, env: Any = None, algo: str | None = None,
             deterministic: bool = True) -> "ModelPolicy":
        cfg = run_config(path)
        if algo is not None and cfg["algo"] != algo:
            raise ValueError(f"{path} is a {cfg['algo']} run, not {algo}")
        if env is not None and env.spec is not None and task_name(env.spec.id) != task_name(cfg["env_id"]):
            raise ValueError(f"{path} was trained on {cfg['env_id']}, not {env.spec.id}")
        return cls(load_model(path).model, cfg.get("frame_stack", 1), deterministic)

    def start_episode(self, env: Any, seed: int | None, info: Mapping[str, Any] | None = None) -> None:
        self._stack = None

    def _stacked(self, obs: np.ndarray, starts: np.ndarray) -> np.ndarray:
        c = obs.shape[-1]
        if self._stack is None or self._stack.shape[0] != obs.shape[0]:
            self._stack = np.zeros(obs.shape[:-1] + (c * self.frame_stack,), obs.dtype)
        self._stack[starts] = 0
        self._stack = np.roll(self._stack, -c, axis=-1)
        self._stack[..., -c:] = obs
        return self._stack.copy()

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if isinstance(observation, Mapping):
            observation = observation["image"]
        obs = np.asarray(observation)
        single = obs.ndim == 3
        if self.frame_stack > 1:
            batch = obs[None] if single else obs
            starts = np.zeros(batch.shape[0], bool) if episode_start is None else \
                np.asarray(episode_start, bool).reshape(-1)
            obs = self._stacked(batch, starts)
            obs = obs[0] if single else obs
        action, state = self.model.predict(obs, state=state, episode_start=episode_start,
                                           deterministic=self.deterministic)
        return np.asarray(action, np.float32), state


# --------------------------------------------------------------------------------------------
# model cards
# --------------------------------------------------------------------------------------------
def _shown(path: Path) -> str:
    """``path`` as the card writes it: relative to the repository (or the working directory)."""
    path = Path(os.path.abspath(path))
    for root in (REPO, Path.cwd()):
        try:
            return path.relative_to(root).as_posix()
        except ValueError:
            continue
    return path.as_posix()


def eval_rows(path: str | os.PathLike) -> list[list[str]]:
    """The rows of a run's ``eval.csv`` (``path``), each a list of its fields as text; none without the file."""
    path = Path(path)
    return [line.split(",") for line in path.read_text().splitlines()[1:]] if path.is_file() else []


def held_out_results(sha256: str, env_id: str, results: str | os.PathLike = RESULTS) -> list[dict[str, Any]]:
    """The held-out rows (seeds :data:`cloth_eval.seeds.TEST_SEEDS`) of the sweeps under ``results``
    (``**/rows*.jsonl.gz``) that ran the model file ``sha256`` on ``env_id``: one entry per rows file
    and condition (``n``, ``success``, ``mean`` normalized performance, ``goal_mode``, the row's ``label``,
    and the sweep's intervals from the ``summary.json`` beside, where it holds that cell)."""
    import gzip

    from cloth_eval.seeds import TEST_SEEDS

    found = []
    for rows_path in sorted(Path(results).glob("**/rows*.jsonl*")):
        opener = gzip.open if rows_path.suffix == ".gz" else open
        cells: dict[str, dict[int, dict[str, Any]]] = {}
        with opener(rows_path, "rt") as fh:
            for line in fh:
                if sha256 not in line:
                    continue
                row = json.loads(line)
                model = (row.get("params") or {}).get("model")
                if isinstance(model, Mapping) and model.get("sha256") == sha256 and row.get("task") == env_id \
                        and row.get("seed") in TEST_SEEDS:
                    cells.setdefault(row.get("condition", "default"), {})[row["seed"]] = row
        summary_path = rows_path.parent / "summary.json"
        per_cell = json.loads(summary_path.read_text()).get("per_cell", {}) if summary_path.is_file() else {}
        for condition, by_seed in cells.items():
            rows = [by_seed[k] for k in sorted(by_seed)]
            entry = {"rows": _shown(rows_path), "condition": condition, "n": len(rows),
                     "seeds": [rows[0]["seed"], rows[-1]["seed"]],
                     "label": rows[0].get("label", rows[0].get("method")),  # format-1 rows: "method"
                     "goal_mode": rows[0].get("goal_mode"),
                     "summaries": sorted(p.name for p in rows_path.parent.glob("summary*.md")),
                     "success": float(np.mean([bool(r["is_success"]) for r in rows])),
                     "mean": float(np.mean([float(r["normalized_performance"]) for r in rows]))}
            cell = per_cell.get(f"{env_id}|{entry['label']}|{condition}", {})
            if cell.get("n") == entry["n"] and abs(cell.get("mean", np.inf) - entry["mean"]) < 1e-9:
                entry["success_ci"], entry["mean_ci"] = cell.get("success_ci"), cell.get("mean_ci")
            found.append(entry)
    return found


def _other_files(sha256: str, algo: str, env_id: str, results: Path) -> list[tuple[str, str, str]]:
    """(plan, label, SHA-256) of the sweeps' ``algo`` cells on ``env_id`` that scored another model file."""
    out = []
    for plan in sorted(results.glob("**/plan.json")):
        seen = set()
        for cell in json.loads(plan.read_text()).get("cells", []):
            sha = ((cell.get("hashed_params") or {}).get("model") or {}).get("sha256")
            if cell.get("method") == algo and cell.get("task") == env_id and sha and sha != sha256 \
                    and (cell.get("label"), sha) not in seen:
                seen.add((cell.get("label"), sha))
                out.append((_shown(plan), str(cell.get("label")), sha))
    return out


def _literal(value: Any) -> str:
    return json.dumps(value) if isinstance(value, str) else repr(value)


def _call(name: str, args: Mapping[str, Any]) -> str:
    return ", ".join([json.dumps(name)] + [f"{k}={_literal(v)}" for k, v in args.items()])


def card_lines(cfg: Mapping[str, Any], model_path: str) -> list[str]:
    """The card's Python lines: make the env, load the model with plain SB3, evaluate it."""
    cls = cfg["algo"].upper()
    make = f"gym.make({_call(cfg['env_id'], env_arguments(cfg))})"
    lines = ["import gymnasium as gym, cloth_envs", f"from stable_baselines3 import {cls}",
             "from stable_baselines3.common.evaluation import evaluate_policy"]
    stack = int(cfg.get("frame_stack", 1))
    if stack > 1:
        lines += ["from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack",
                  f"env = VecFrameStack(DummyVecEnv([lambda: {make}]), n_stack={stack})"]
    else:
        lines.append(f"env = {make}")
    return lines + [f"model = {cls}.load({json.dumps(model_path)})",
                    "print(evaluate_policy(model, env, n_eval_episodes=2))"]


def _pct(x: float) -> str:
    return f"{100 * x:.0f}%"


def _budget(cfg: Mapping[str, Any]) -> str:
    out = f"{cfg['total_timesteps']:,} env steps ({cfg['n_envs']} envs, seed {cfg['seed']})"
    if cfg.get("num_timesteps") is not None:
        out += f", trained to {cfg['num_timesteps']:,}"
    wall = cfg.get("train_wall_s")
    if wall is None:
        return out + "; wall time not recorded"
    out += f"; wall time {wall:,.1f} s (`train_wall_s`" + (
        ")" if "last_run" in cfg else
        "; a run from before `last_run` was recorded that was stopped and resumed kept only the time after its resume)")
    cpu = cfg.get("train_cpu_s")
    return out + ("" if cpu is None else f", CPU time {cpu:,.1f} s (`train_cpu_s`)")


def _held_out_lines(sha: str, algo: str, task: str, results: str | os.PathLike) -> list[str]:
    held = held_out_results(sha, task, results)
    lines = []
    for source in dict.fromkeys(h["rows"] for h in held):
        group = [h for h in held if h["rows"] == source]
        h = next((g for g in group if g["condition"] == "default"), group[0])
        ci = lambda k, f: f" [{f(h[k][0])}, {f(h[k][1])}]" if h.get(k) else ""  # noqa: E731
        lines.append(f"- `{source}`, condition `{h['condition']}` (goal mode `{h['goal_mode']}`, "
                     f"{h['n']} episodes, seeds {h['seeds'][0]}-{h['seeds'][1]}): success {_pct(h['success'])}"
                     f"{ci('success_ci', _pct)}, mean normalized performance {h['mean']:+.2f}"
                     f"{ci('mean_ci', lambda x: f'{x:+.2f}')}.")
        rest = [g for g in group if g is not h]
        if rest:
            low, high = _pct(min(g["success"] for g in rest)), _pct(max(g["success"] for g in rest))
            tables = ", ".join(f"`{t}`" for t in h["summaries"])
            lines.append(f"  {len(rest)} other conditions in the same rows: success "
                         f"{low if low == high else f'{low}-{high}'}, mean normalized performance "
                         f"{min(g['mean'] for g in rest):+.2f} to {max(g['mean'] for g in rest):+.2f}"
                         + (f" ({tables} beside them)." if tables else "."))
    if not held:
        lines.append("No held-out result found for this file: no row of `benchmarks/results/**/rows*.jsonl.gz` "
                     "names its SHA-256.")
    for plan, label, other in _other_files(sha, algo, task, Path(results)):
        lines.append(f"- Not this model: the `{label}` rows of `{plan}` on {task} scored another file "
                     f"(SHA-256 `{other[:12]}...`).")
    return lines


def model_card(run: str | os.PathLike, results: str | os.PathLike = RESULTS) -> str:
    """The model card (Markdown) of run or export folder ``run``: algorithm, task, env arguments,
    budget, validation and held-out results (:func:`held_out_results` under ``results``) and the
    lines that load and evaluate the model with plain SB3 from the repository's root."""
    run = _run_dir(run)
    cfg = run_config(run)
    file = _model_file(run)
    sha = cfg.get("sha256", {}).get(file.name) or file_sha256(file)
    algo, task, cls = cfg["algo"], cfg["env_id"], cfg["algo"].upper()
    args = env_arguments(cfg)
    versions = cfg.get("versions", {})
    rows = eval_rows(run / "eval.csv")
    stack = int(cfg.get("frame_stack", 1))
    shape = "x".join(str(k) for k in cfg.get("model_observation_shape", []))
    if rows:
        best = max(rows, key=lambda r: float(r[2]))
        valid = (f"normalized performance {float(best[2]):+.2f}, success {_pct(float(best[3]))}, at "
                 f"{int(best[0]):,} steps (the best of {len(rows)} evaluations on seeds "
                 f"{cfg['eval_seeds'][0]}-{cfg['eval_seeds'][-1]}; `eval.csv`)")
    else:
        valid = "not recorded (no `eval.csv`)"
    kind = {"best_model.zip": "the best validation model", "final_model.zip": "the final model"}[file.name]
    if args.get("obs_mode") == "state":
        seen, observation = "state", f"{shape} float32: grippers, keypoints and particles"
    else:
        size = args["image_size"]
        seen = "pixels, " + (f"{size}x{size}" if isinstance(size, int) else "x".join(str(k) for k in size))
        observation = f"{shape} uint8, channels first; SB3 transposes the env's images itself"
    lines = [f"# {cls} on {task} ({seen})", "",
             f"`{file.name}`: {kind} of a Stable-Baselines3 {cls} run (`{cfg['policy']}`)"
             + (", saved without the optimizers' state (inference only; a training cannot resume from it)"
                if cfg.get("exported_from") else "") + ". Written by `cloth_eval.rl_models.model_card` from "
             "`config.json` and `eval.csv`.", "",
             "| | |", "|---|---|",
             f"| algorithm | {cls}, `{cfg['policy']}`; stable-baselines3 {versions.get('stable_baselines3', '?')}, "
             f"torch {versions.get('torch', '?')} |",
             f"| task | `{task}` |",
             f"| env arguments | `{', '.join(f'{k}={_literal(v)}' for k, v in args.items())}` (the model's "
             f"observation: {observation}) |",
             f"| frame stack | {'none' if stack == 1 else f'{stack} frames (`VecFrameStack`, below)'} |",
             f"| training budget | {_budget(cfg)} |",
             f"| best validation | {valid} |",
             f"| SHA-256 of `{file.name}` | `{sha}` |", "", "## Held-out result", ""]
    lines += _held_out_lines(sha, algo, task, results)
    model_path = _shown(file)
    lines += ["", "## Load and evaluate", "",
              "From the repository's root (`pip install -e .`); `gym.make` takes the env arguments above:", "",
              "```python", *card_lines(cfg, model_path), "```", "",
              f"`{cls}.load` unpickles SB3's zip; `cloth_eval.rl_models.load_model(\"{_shown(run)}\")` loads it "
              "without unpickling and returns its `env_id` and `env_kwargs` with it. In a sweep: "
              f"`{{method: {algo}, params: {{model: {_shown(run)}}}}}`.", ""]
    return "\n".join(lines)


def write_model_card(run: str | os.PathLike, results: str | os.PathLike = RESULTS) -> Path:
    """Write :func:`model_card` to ``README.md`` in ``run``; returns its path."""
    path = _run_dir(run) / "README.md"
    path.write_text(model_card(run, results))
    return path
