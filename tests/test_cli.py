"""The command lines: a user's mistake is one line on stderr (exit status 2), the traceback only with
--debug."""

from __future__ import annotations

import pytest

from cloth_eval.cli import run_cli
from scripts import evaluate_servo


def test_a_user_mistake_is_one_line_and_debug_shows_the_traceback(capsys, tmp_path) -> None:
    argv = ["--env", "ClothFold-v0", "--method", "how", "--seeds", "2000", "--out", str(tmp_path / "x")]
    assert run_cli(evaluate_servo.main, argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: method 'how' needs ['dictionary']")
    assert "--debug shows the traceback" in err and "Traceback" not in err
    with pytest.raises(ValueError, match=r"method 'how' needs \['dictionary'\]"):
        run_cli(evaluate_servo.main, argv + ["--debug"])


def test_a_setting_outside_its_rule_is_refused_by_name(capsys, tmp_path) -> None:
    argv = ["--method", "how", "--dictionary", str(tmp_path / "none.npz"), "--stall-speed", "2",
            "--seeds", "2000", "--out", str(tmp_path / "x")]
    assert run_cli(evaluate_servo.main, argv) == 2
    assert capsys.readouterr().err.startswith("error: stall_speed must be a number in (0, 1], got 2.0")
    with pytest.raises(SystemExit):
        evaluate_servo.main(["--method", "interaction", "--rho", "0.1"])
    assert "--method interaction takes no --rho" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        evaluate_servo.main(["--approach-rise", "x"])
    assert "expected a number in [0, inf) or None (off), got 'x'" in capsys.readouterr().err


def test_a_programming_error_is_not_hidden() -> None:
    def broken(argv):
        raise KeyError("bug")

    with pytest.raises(KeyError):
        run_cli(broken, [])
    assert run_cli(lambda argv: None, []) == 0 and run_cli(lambda argv: 3, []) == 3
