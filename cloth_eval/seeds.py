"""Seed ranges and seed-list parsing: one split for every script, benchmark and training run.

Every method is trained on one range and scored on another, so no number in a table comes from a
seed its method saw. The ranges are disjoint:

=============  ==============  ===========================================================
split          seeds           used for
=============  ==============  ===========================================================
``demos``      0 - 499         demonstrations behind the dictionaries
``validation`` 500 - 1999      parameter choices (servo gains: 500 - 509; Minari reference scores:
                               1000 - 1002; the RL evaluation callback: 1500 - 1504)
``test``       2000 - 2999     every held-out table (servo, RL, experts: 2000 - 2019 / 2049)
``rl_train``   10000 +         the RL training envs (``10000 + 100 * run seed + env rank``)
=============  ==============  ===========================================================

An RL training env is seeded once with its base seed and then auto-resets from its own
generator, so its episodes never reuse a seed of the other ranges' ``reset(seed=...)`` calls.
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

SPLITS: dict[str, range] = {
    "demos": range(0, 500),
    "validation": range(500, 2000),
    "test": range(2000, 3000),
    "rl_train": range(10_000, 1_000_000),
}
RL_EVAL_SEEDS = tuple(range(1500, 1505))
TEST_SEEDS = tuple(range(2000, 2020))


def parse_seeds(text: str | Sequence[int]) -> list[int]:
    """``"0-19"`` -> [0..19]; ``"1,5,9-11"`` -> [1, 5, 9, 10, 11]; a sequence is returned as a list."""
    if not isinstance(text, str):
        seeds = [int(s) for s in text]
        if not seeds:
            raise ValueError("seeds: empty list; give at least one seed, e.g. '0-19'")
        return seeds
    seeds = []
    for part in text.replace(" ", "").split(","):
        if not part:
            continue
        low, sep, high = part.partition("-")
        if not low.isdigit() or (sep and not high.isdigit()):
            raise ValueError(f"seeds: bad range {part!r}; use e.g. '0-19' or '1,5,9-11'")
        a, b = int(low), int(high) if sep else int(low)
        if b < a:
            raise ValueError(f"seeds: empty range {part!r}")
        seeds.extend(range(a, b + 1))
    if not seeds:
        raise ValueError(f"seeds: no seeds in {text!r}")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds: repeated seeds in {text!r}")
    return seeds


def split_of(seed: int) -> str:
    """The name of the split that holds ``seed`` (ValueError outside every split)."""
    for name, r in SPLITS.items():
        if seed in r:
            return name
    raise ValueError(f"seed {seed} lies in no split; the splits are "
                     + ", ".join(f"{k} {r.start}-{r.stop - 1}" for k, r in SPLITS.items()))


def rl_train_seed(run_seed: int, rank: int = 0) -> int:
    """The base seed of RL training env ``rank`` of run ``run_seed`` (in the ``rl_train`` split)."""
    if not 0 <= rank < 100:
        raise ValueError(f"rank must be in 0..99, got {rank}")
    if run_seed < 0:
        raise ValueError(f"run_seed must be >= 0, got {run_seed}")
    return SPLITS["rl_train"].start + 100 * int(run_seed) + int(rank)


def check_split_seeds(name: str, value: Any, split: str) -> tuple[int, ...]:
    """Distinct seeds of ``split``: ``"a-b,c"``, an integer or a list of integers; else ValueError (TypeError
    for a value of the wrong kind) naming ``name``, the value and what is allowed."""
    from cloth_envs.validation import check_int

    if isinstance(value, bool) or value is None or not isinstance(value, (int, str, Iterable)):
        raise TypeError(f"{name} must be seeds like '2000-2019', '2000,2005' or a list of integers, got {value!r}")
    if isinstance(value, int):
        value = [value]
    ints = value if isinstance(value, str) else [check_int(f"{name}[{i}]", v) for i, v in enumerate(value)]
    try:
        seeds = parse_seeds(ints)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name}: {exc}") from None
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"{name} must not repeat seeds, got {value!r}")
    r = SPLITS[split]
    for s in seeds:
        try:
            got = split_of(s)
        except ValueError:
            got = "no split"
        if got != split:
            raise ValueError(f"{name}: seed {s} lies in {got!r}, not in the {split} split {r.start}-{r.stop - 1} "
                             "(cloth_eval.seeds keeps training and evaluation seeds disjoint)")
    return tuple(seeds)
