"""The soak benchmark, short: every registered id in its own subprocess (CI runs this)."""

from __future__ import annotations

import cloth_envs
from benchmarks.soak import VARIANTS, run_soak


def test_short_soak_on_every_registered_id() -> None:
    ids = list(cloth_envs.TASKS)
    results = run_soak(ids, steps=30, seed=0, timeout=120, progress=False)
    assert [r["id"] for r in results] == ids
    for r in results:
        assert r["returncode"] == 0 and not r["timed_out"], r
        assert r["steps"] == 30 and r["episodes"] >= len(VARIANTS) + 1, r  # warm-up per variant, then the soak
        assert r["exceptions"] == 0 and r["non_finite"] == 0 and r["segfaults"] == 0, r
        assert 50 < r["rss_start_mib"] < 4096 and abs(r["rss_growth_mib"]) < 50, r


def test_a_crashed_worker_counts_as_a_segfault(monkeypatch) -> None:
    import subprocess

    real_run = subprocess.run

    def crash(cmd, **kwargs):  # the worker dies by SIGSEGV before writing its result
        return real_run(["python3", "-c", "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"], **kwargs)

    monkeypatch.setattr(subprocess, "run", crash)
    (result,) = run_soak(list(cloth_envs.TASKS)[:1], steps=5, progress=False, timeout=30)
    assert result["segfaults"] == 1 and result["signal"] == "SIGSEGV" and result["steps"] == 0
