"""Per-step latency of the dictionary controller's sparse coding, on one thread.

Synthetic part (no images): features ``s(r) = cos(W r + b)`` (random Fourier features of a 6-D
configuration, so the words are correlated but not low-rank), ``N_dic`` words sampled from random
trajectories by :func:`build_dictionary` (every sampled pair kept, no K-means: the solve cost is
what is measured), then closed-loop servo episodes with :class:`DictionaryServoPolicy`
(``rho=0.1``, ``max_atoms=32``, the policy defaults). Reported:
coding ms/step (``Dᵀe`` plus the Lasso solve plus the velocity) with cold starts and with
per-env warm starts, the median number of active atoms, and the ratio target / measured (1.5 ms
target; >= 1 meets it, as in every :mod:`benchmarks.records` figure).

Image part (when ``how_policy.features`` is importable): 128x128 synthetic cloth images
(``cloth_image`` with a 6-D configuration: centre, radius, wrinkle amplitude, colour shift), the
``how+hog`` feature, a 500-word dictionary (K-means of 2000 sampled pairs, as in the paper), and
features-plus-coding ms/step through ``predict()`` against the 3 ms target, with the N words and
with the goal-local words of every frame of the 6 demonstrations (``local_stride=1, local_demos=6``:
294 words, about the 330 that ClothPlace-v0's servo codes over on its last goal), and with those
and 80 pose words on a final approach (ClothPlace-v0's last goal; the one-off cost of making the
pose words is printed and recorded beside it).

Usage::

    python -m benchmarks.perf_controller [--repeats 5] [--steps 30] [--rho 0.1] [--max-atoms 32|none] [--no-images]
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from benchmarks import records
from cloth_eval.cli import run_cli
from how_policy.dictionary import build_dictionary
from how_policy.policy import DictionaryServoPolicy
from how_policy.settings import HowSettings

CODING_TARGET_MS = 1.5  # D ~ 3000, N = 500, one thread
STEP_TARGET_MS = 3.0  # features (128x128) plus coding, N <= 500
N_DICS = (100, 200, 500)
DIMS = (1000, 3000)
NDOF = 6


def _fourier_model(D: int, rng: np.random.Generator) -> Callable[[np.ndarray], np.ndarray]:
    W = rng.standard_normal((D, NDOF)) * 4.0  # ~ one feature period over 1.5 config units
    b = rng.uniform(0, 2 * np.pi, D)

    def s(r: np.ndarray) -> np.ndarray:
        return (np.cos(np.atleast_2d(r) @ W.T + b) / np.sqrt(D)).astype(np.float32)

    return s


def _synthetic_dictionary(D: int, n_dic: int, rng: np.random.Generator):
    s = _fourier_model(D, rng)
    feats, confs = [], []
    for _ in range(10):
        r = rng.uniform(-0.1, 0.1, NDOF) + np.cumsum(rng.uniform(-1, 1, (60, NDOF)) * 0.015, axis=0)
        feats.append(s(r))
        confs.append(r)
    return s, build_dictionary(feats, confs, n_dic, n_dic, 10.0, rng)


def _episode(policy: DictionaryServoPolicy, s, rng: np.random.Generator, steps: int) -> tuple[float, float, float]:
    """Closed loop on the synthetic model; (mean ms/step of predict_features, median active
    atoms, final/initial config error)."""
    r = rng.uniform(-0.1, 0.1, NDOF)
    goal = rng.uniform(-0.1, 0.1, NDOF)
    g = s(goal)[0]
    e0 = np.linalg.norm(r - goal)
    ks = []
    t_total = 0.0
    for t in range(steps):
        x = s(r)[0]
        t0 = time.perf_counter()
        a = policy.predict_features(x, g, episode_start=[t == 0])
        t_total += time.perf_counter() - t0
        st = policy.last_solution(0)
        if st is not None:
            ks.append(st.active.size)
        r = r + 0.015 * a
    return t_total / steps * 1e3, float(np.median(ks)) if ks else float("nan"), float(np.linalg.norm(r - goal) / e0)


def _bench_synthetic(args, record: records.Record) -> list[dict]:
    rows = []
    for D in DIMS:
        for n_dic in N_DICS:
            rng = np.random.default_rng(args.seed)
            s, vfd = _synthetic_dictionary(D, n_dic, rng)
            res = {"D": D, "N": n_dic}
            for mode in ("cold", "warm"):
                pol = DictionaryServoPolicy(vfd, None, settings=args.settings, warm_start=(mode == "warm"))
                if mode == "cold":  # record the active-set size with a warm twin (same solutions)
                    probe = DictionaryServoPolicy(vfd, None, settings=args.settings, warm_start=True)
                    _, res["k"], res["final_rel_err"] = _episode(probe, s, np.random.default_rng(1), args.steps)
                _episode(pol, s, np.random.default_rng(1), 3)  # warm-up
                times = [_episode(pol, s, np.random.default_rng(1), args.steps)[0] for _ in range(args.repeats)]
                res[mode] = min(times)
                res[mode + "_median"] = float(np.median(times))
            rows.append(res)
            print(
                f"D={D:5d} N_dic={n_dic:4d}  coding cold {res['cold']:.3f} ms/step "
                f"(median {res['cold_median']:.3f})  warm {res['warm']:.3f} ms/step "
                f"(median {res['warm_median']:.3f})  active atoms {res['k']:.0f}  "
                f"servo error left {res['final_rel_err']:.1%}",
                flush=True,
            )
            target = CODING_TARGET_MS if (D, n_dic) == (3000, 500) else None  # the target's setting
            config = dict(part="synthetic", D=D, N_dic=n_dic)
            for mode in ("cold", "warm"):
                record.add("coding_ms_per_step", res[mode], "ms", target, higher_is_better=False, start=mode, **config)
                record.add("coding_ms_per_step_median", res[mode + "_median"], "ms", higher_is_better=False,
                           start=mode, **config)
            record.add("active_atoms", res["k"], "words", **config)
            record.add("servo_error_left", 100 * res["final_rel_err"], "%", higher_is_better=False, **config)
    return rows


def _bench_images(args, record: records.Record) -> None:
    try:
        from how_policy.features import make_feature
        from how_policy.features.synthetic import cloth_image, table_image
    except Exception as exc:  # the feature package is optional here
        print(f"image part skipped: how_policy.features not importable ({exc})")
        return
    rng = np.random.default_rng(args.seed)

    def render(r: np.ndarray) -> np.ndarray:
        # r: centre (y, x), radius, wrinkle amplitude, cloth colour shift (2); fixed draw seed
        cloth = (46 + 200 * r[4], 84 + 200 * r[5], 170)
        return cloth_image(np.random.default_rng(7), 128, 128, wrinkles=8, wrinkle_amplitude=0.3 + r[3],
                           radius=0.3 + r[2], center=(r[0], r[1]), cloth=cloth, noise=1.0)

    feat = make_feature("how+hog")
    feat.set_background(table_image(np.random.default_rng(7), 128, 128, noise=1.0))
    feat.fit([render(np.zeros(NDOF))])
    feats, confs = [], []
    for _ in range(6):
        r = rng.uniform(-0.05, 0.05, NDOF) + np.cumsum(rng.uniform(-1, 1, (50, NDOF)) * 0.01, axis=0)
        r[:, 2:] = np.clip(r[:, 2:], -0.1, 0.1)
        feats.append(np.stack([feat(render(x)) for x in r]))
        confs.append(r)
    t0 = time.perf_counter()
    # K-means, as in the paper; local_stride adds the goal-local words (the N words are unchanged)
    vfd = build_dictionary(feats, confs, 2000, 500, 10.0, rng, feat.config(), local_stride=1)
    t_build = time.perf_counter() - t0
    goal = np.zeros(NDOF)
    # the N words; the goal-local words of all 6 demos (294 words, about the 330 of ClothPlace-v0's 10 demos);
    # those and 80 pose words on a final approach from the first step (ClothPlace-v0's last goal; a
    # top-down homography, 1 cm a pixel; the 6-D r read as two grippers' positions)
    homography = np.array([[100.0, 0.0, 63.5], [0.0, -100.0, 63.5], [0.0, 0.0, 1.0]])
    for local_demos, pose_words in ((None, None), (6, None), (6, 80)):
        extra = {} if pose_words is None else dict(pose_words=pose_words, goal_mode="sequence", approach_error=1e9,
                                                   approach_speed=1.0, approach_rise=None)
        pol = DictionaryServoPolicy(vfd, feat, settings=args.settings, local_demos=local_demos, **extra)
        pol.set_goals([render(goal)])
        t_pose = 0.0
        if pose_words is not None:
            pol.set_scene(table_image(np.random.default_rng(7), 128, 128, noise=1.0), homography)
            t0 = time.perf_counter()
            pol._pose_coder(pol.goal_features[0])  # made once per goal, at its first step on the final approach
            t_pose = time.perf_counter() - t0
        slot = "lasso" if local_demos is None else "lasso_local"
        best_total = best_feat = float("inf")
        ks = []
        for rep in range(args.repeats + 1):  # closed-loop episodes; the first is a warm-up
            r = np.random.default_rng(5).uniform(-0.05, 0.05, NDOF)
            imgs, total = [], 0.0
            for t in range(args.steps):
                img = render(r)
                t0 = time.perf_counter()
                a, _ = pol.predict(img if pose_words is None else {"image": img, "configuration": r},
                                   episode_start=[t == 0])
                total += time.perf_counter() - t0
                ks.append(pol.last_solution(0, slot).active.size)
                imgs.append(img)
                r = r + 0.015 * a
            t0 = time.perf_counter()
            for img in imgs:
                feat(img)
            if rep:
                best_feat = min(best_feat, (time.perf_counter() - t0) / len(imgs) * 1e3)
                best_total = min(best_total, total / len(imgs) * 1e3)
        words = (f"N_dic=500 (K-means of 2000 pairs, built in {t_build:.1f} s)" if local_demos is None else
                 f"goal-local words of {local_demos} demos "
                 f"({vfd.local_words(pol.goal_features[0], local_demos)[0].shape[0]} words)")
        if pose_words is not None:
            words += f" and {pose_words} pose words (made once in {t_pose:.3f} s)"
            record.add("pose_words_build_s", t_pose, "s", part="images", feature="how+hog", image="128x128",
                       pose_words=pose_words)
        print(
            f"128x128 how+hog (D={vfd.feature_dim}), {words}, "
            f"median {np.median(ks):.0f} active atoms: features {best_feat:.3f} ms + coding "
            f"{best_total - best_feat:.3f} ms = {best_total:.3f} ms/step via predict(); "
            f"ratio {STEP_TARGET_MS:.0f} ms target / measured {STEP_TARGET_MS / best_total:.2f} (>= 1 meets it)"
        )
        config = dict(part="images", feature="how+hog", image="128x128", N_dic=500, D=vfd.feature_dim,
                      **({} if local_demos is None else {"local_demos": local_demos}),
                      **({} if pose_words is None else {"pose_words": pose_words}))
        record.add("features_plus_coding_ms_per_step", best_total, "ms", STEP_TARGET_MS, higher_is_better=False,
                   **config)
        record.add("features_ms_per_step", best_feat, "ms", **config)


def main(argv: list[str] | None = None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5, help="timed episodes per setting (best is reported)")
    p.add_argument("--steps", type=int, default=30, help="servo steps per episode")
    coding = [s for s in HowSettings.settings() if s.group == "Coding" and s.rule.kind != "flag"
              and s.name != "local_demos"]  # the benchmark times with and without goal-local words itself
    for setting in coding:
        setting.add_argument(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-images", action="store_true", help="skip the features-plus-coding part")
    records.add_json_argument(p)
    args = p.parse_args(argv)
    args.settings = HowSettings.from_values({s.name: getattr(args, s.name) for s in coding
                                            if getattr(args, s.name) is not None})
    record = records.Record("controller", packages=("scikit-learn",))
    with threadpool_limits(limits=1):
        rows = _bench_synthetic(args, record)
        big = [r for r in rows if r["D"] == 3000 and r["N"] == 500][0]
        print(
            f"target: coding < {CODING_TARGET_MS} ms at D=3000, N_dic=500 -> ratio (target / measured) cold "
            f"{CODING_TARGET_MS / big['cold']:.2f}, warm {CODING_TARGET_MS / big['warm']:.2f} (>= 1 meets it)"
        )
        if not args.no_images:
            _bench_images(args, record)
    record.finish(args.json)
    return rows


if __name__ == "__main__":
    sys.exit(run_cli(main))
