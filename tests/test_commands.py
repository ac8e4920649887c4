"""The console commands of ``[project.scripts]`` (cloth_eval.commands), as ``pip install -e .`` installs
them next to this Python: each prints its usage, a user's mistake is one line on stderr with exit
status 2, and ``--debug`` shows the traceback."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cloth_eval import commands

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
# One bad argument per command, refused before any work starts.
MISTAKES = {
    "cloth-sweep": (["no-such-config.yml"], "error: no sweep config at no-such-config.yml"),
    "cloth-train": (["--algo", "ppo", "--hyperparams", "no-such-hyperparams.yml"],
                    "error: [Errno 2] No such file or directory: 'no-such-hyperparams.yml'"),
    "cloth-eval": (["--method", "how", "--seeds", "2000"], "error: method 'how' needs ['dictionary']"),
    "cloth-demos": (["--seeds", "abc"], "error: seeds: bad range 'abc'"),
    "cloth-fit": (["--env", "ClothFold-v0", "--out", "fit", "--dictionary-seeds", "0"],
                  "error: --dictionary-seeds must name at least two distinct seeds"),
}


def _run(command: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    path = BIN / command
    if not path.is_file():
        pytest.fail(f"{path} is missing: install the commands with `pip install -e .`")
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.run([str(path), *args], capture_output=True, text=True, timeout=300, cwd=cwd, env=env)


def test_the_commands_are_the_ones_pyproject_installs() -> None:
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {name: f"cloth_eval.commands:{module}_main" for name, module in commands.COMMANDS.items()}
    assert set(MISTAKES) == set(scripts)
    for module in commands.COMMANDS.values():
        assert callable(getattr(commands, f"{module}_main"))


@pytest.mark.parametrize("command", sorted(MISTAKES))
def test_each_command_prints_its_usage(command, tmp_path) -> None:
    done = _run(command, "--help", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith(f"usage: {command} ")


@pytest.mark.parametrize("command", sorted(MISTAKES))
def test_a_mistake_is_one_line_and_debug_shows_the_traceback(command, tmp_path) -> None:
    args, message = MISTAKES[command]
    done = _run(command, *args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stderr.count("\n") == 1 and done.stderr.startswith(message), done.stderr[-2000:]
    assert "Traceback" not in done.stderr and "--debug shows the traceback" in done.stderr
    debug = _run(command, *args, "--debug", cwd=tmp_path)
    assert debug.returncode != 0 and "Traceback (most recent call last)" in debug.stderr
    assert list(tmp_path.iterdir()) == []  # refused before writing anything
