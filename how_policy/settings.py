"""The servos' settings as data.

Each setting is one field of a frozen dataclass, declared once with its default, its one-line meaning
and the values it allows (a :class:`Rule`). The groups:

* :class:`ActionShaping`: gain, saturation, the held edge's length;
* :class:`GoalSchedule`: when a goal of a sequence counts as reached (the stall rule), holding still and
  how a goal of a set is chosen;
* :class:`FinalApproach`: the slow final approach on the last goal of a sequence;
* :class:`Coding`: the sparse coding of the dictionary servo;
* :class:`PoseWords`: the dictionary servo's pose words on the final approach;
* :class:`JacobianFit`, :class:`BroydenUpdate`: the classical servos' Jacobian;
* :class:`Meeting`: the hand-meeting servo's target and gain (:class:`MeetingSettings`).

A servo class takes one :class:`ServoSettings` subclass (:class:`HowSettings`,
:class:`InteractionSettings`, :class:`BroydenSettings`); :meth:`ServoSettings.from_values` builds it
from flat setting names (``{"gain": 4, "stall_speed": 0.5}``), the form the method registry, the CLI
and the sweep configs use, all derived from these fields.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .validation import check_bool, check_choice, check_integer, check_number

__all__ = [
    "ActionShaping",
    "BroydenSettings",
    "BroydenUpdate",
    "Coding",
    "FinalApproach",
    "GoalSchedule",
    "HowSettings",
    "InteractionSettings",
    "JacobianFit",
    "Meeting",
    "MeetingSettings",
    "PoseWords",
    "Rule",
    "ServoSettings",
    "Setting",
    "SettingGroups",
]


@dataclass(frozen=True)
class Rule:
    """The values a setting allows.

    :param kind: ``"number"`` (a real), ``"integer"``, ``"flag"`` (True / False) or ``"choice"``.
    :param low: the smallest value (numbers and integers; None: no bound).
    :param high: the largest value (None: no bound).
    :param low_open: ``low`` itself excluded (numbers).
    :param high_open: ``high`` itself excluded (numbers).
    :param optional: None is allowed (it switches the setting off).
    :param choices: the allowed values of a ``"choice"``.
    """

    kind: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    optional: bool = False
    choices: tuple[str, ...] = ()

    def check(self, name: str, value: Any) -> Any:
        """``value`` checked (numbers as float, integers as int); ValueError naming ``name``, the value
        and what is allowed."""
        if self.kind == "number":
            return check_number(name, value, low=self.low if self.low is not None else -np.inf,
                                low_open=self.low_open, high=self.high, high_open=self.high_open, none=self.optional)
        if self.kind == "integer":
            return check_integer(name, value, low=self.low, high=self.high, none=self.optional)
        if self.kind == "flag":
            return check_bool(name, value)
        return check_choice(name, value, self.choices)

    def allowed(self) -> str:
        """What the rule allows, in words (the settings table's column)."""
        if self.kind == "flag":
            return "True or False"
        if self.kind == "choice":
            return " or ".join(repr(c) for c in self.choices)
        if self.kind == "integer":
            if self.high is None:
                return ("None or " if self.optional else "") + f"an integer >= {self.low:g}"
            return ("None or " if self.optional else "") + f"an integer in [{self.low:g}, {self.high:g}]"
        low = "-inf" if self.low is None else f"{self.low:g}"
        high = "inf" if self.high is None else f"{self.high:g}"
        text = (f"a number in {'(' if self.low_open or self.low is None else '['}{low}, {high}"
                f"{')' if self.high_open or self.high is None else ']'}")
        return text + (" or None (off)" if self.optional else "")

    def parse(self, text: str) -> Any:
        """A command-line value: ``none`` for None where allowed, else a number, integer or choice."""
        if self.optional and text.lower() == "none":
            return None
        try:
            if self.kind == "number":
                return float(text)
            if self.kind == "integer":
                return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {self.allowed()}, got {text!r}") from None
        return text


def setting(default: Any, meaning: str, rule: Rule) -> Any:
    """A settings field: its default, its one-line meaning and its :class:`Rule`."""
    return field(default=default, metadata={"meaning": meaning, "rule": rule})


def _number(low: float | None = None, high: float | None = None, *, low_open: bool = False,
            high_open: bool = False, optional: bool = False) -> Rule:
    return Rule("number", low, high, low_open, high_open, optional)


def _integer(low: int | None = None, high: int | None = None, *, optional: bool = False) -> Rule:
    return Rule("integer", low, high, optional=optional)


_FLAG = Rule("flag")


@dataclass(frozen=True)
class Setting:
    """One setting as the registry, the CLI and the docs see it."""

    name: str
    group: str
    default: Any
    meaning: str
    rule: Rule

    def add_argument(self, parser: Any, defaults: str | None = None) -> None:
        """Its ``--flag`` on an argparse parser, default None (the setting's own); ``defaults``: the
        help's text on the default (else the default itself)."""
        flag = "--" + self.name.replace("_", "-")
        text = f"{self.meaning} ({defaults or f'default {self.default!r}'})"
        if self.rule.kind == "flag":
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=None, help=text)
        else:
            parser.add_argument(flag, type=self.rule.parse, default=None, metavar=self.rule.kind.upper(),
                                choices=self.rule.choices or None, help=text)


class _Group:
    """Checks every field against its rule after construction (numbers become floats)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            rule = f.metadata.get("rule")
            if rule is not None:
                object.__setattr__(self, f.name, rule.check(f.name, getattr(self, f.name)))


@dataclass(frozen=True)
class ActionShaping(_Group):
    """How a velocity becomes the env's action."""

    gain: float = setting(2.0, "λ in 1/s: v = -λ (estimate of r - r*)", _number(0.0, low_open=True))
    saturation: str = setting("scale", "'scale' shrinks an action until its largest component is 1 (keeps the "
                                       "direction); 'clip' clips each component", Rule("choice", choices=("scale",
                                                                                                        "clip")))
    keep_separation: bool = setting(False, "correct every action so that the two grippers keep the distance they "
                                           "had at the episode's first step (reads the robot's configuration)", _FLAG)


@dataclass(frozen=True)
class GoalSchedule(_Group):
    """When a goal of a sequence counts as reached, when the servo holds still, how a goal of a set is chosen."""

    reach_tol: float = setting(0.1, "a sequence goal is reached once its feature error falls below this share of "
                                    "its error at the first step", _number(0.0))
    stall_window: int = setting(5, "a sequence goal also counts as reached once the smallest relative error of the "
                                   "last this many steps is no real progress on the smallest before (0: off)",
                                _integer(0))
    stall_progress: float = setting(0.05, "the share by which the error must fall over the stall window to count "
                                          "as progress", _number(0.0, 1.0, high_open=True))
    stall_speed: float = setting(1.0, "a goal may count as converged only once the commanded speed is at most this "
                                      "share of its speed at the goal's first step (1: off)",
                                 _number(0.0, 1.0, low_open=True))
    stall_drop: float = setting(0.0, "a goal may count as converged only once its relative error has fallen by "
                                     "this share since the goal's first step (0: off)",
                                _number(0.0, 1.0, high_open=True))
    hold_converged: bool = setting(False, "hold still for the rest of the episode once converged, by the stall "
                                          "rule, on the last goal left", _FLAG)
    set_choice_rows: float | None = setting(None, "in set mode, choose the goal by the grey-level difference of "
                                                  "this top share of the image rows (where a person's hands are) "
                                                  "instead of the whole image's feature error (None: the feature "
                                                  "error)", _number(0.0, 1.0, low_open=True, optional=True))


@dataclass(frozen=True)
class FinalApproach(_Group):
    """The final approach on the last goal of a sequence."""

    approach_error: float | None = setting(None, "the relative error of the last goal below which the final "
                                                 "approach starts (None: no final approach)",
                                           _number(0.0, low_open=True, optional=True))
    approach_speed: float = setting(0.2, "the largest action component on the final approach",
                                    _number(0.0, 1.0, low_open=True))
    approach_rise: float | None = setting(0.03, "on the final approach, hold still once the relative error rises "
                                                "this share above its smallest value (None: never)",
                                          _number(0.0, optional=True))


@dataclass(frozen=True)
class Coding(_Group):
    """The sparse coding of the error over the dictionary's words."""

    rho: float = setting(0.1, "relative L1 penalty: α = rho |Dᵀe|_∞ per step", _number(0.0, 1.0, low_open=True,
                                                                                       high_open=True))
    alpha: float | None = setting(None, "a fixed L1 penalty instead of rho (None: rho)", _number(0.0, optional=True))
    solver: str = setting("homotopy", "the Lasso solver", Rule("choice", choices=("homotopy", "lars")))
    max_atoms: int | None = setting(32, "at most this many words per solve (None: the exact Lasso)",
                                    _integer(1, optional=True))
    warm_start: bool = setting(True, "start each env's solve from its previous solution (only speed changes)",
                               _FLAG)
    local_demos: int | None = setting(None, "on a final goal, code over the goal-local words of this many "
                                            "demonstrations that end nearest it (None: all words)",
                                      _integer(1, optional=True))

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.max_atoms is not None and self.solver == "lars":
            raise ValueError(f"max_atoms={self.max_atoms} needs solver='homotopy'; pass max_atoms=None with "
                             "solver='lars'")


@dataclass(frozen=True)
class PoseWords(_Group):
    """Pose words: the goal image's cloth moved on the table plane, coded on the final approach."""

    pose_words: int | None = setting(None, "on the final approach, also code over this many pose words of the "
                                           "goal and move the grippers in the table plane by that estimate "
                                           "(None: off)", _integer(2, optional=True))
    pose_shift: float = setting(0.06, "the pose words' largest shift on the table, metres",
                                _number(0.0, 0.5, low_open=True))
    pose_turn: float = setting(0.15, "the pose words' largest turn, radians", _number(0.0, np.pi / 2))


@dataclass(frozen=True)
class JacobianFit(_Group):
    """The classical servos' Jacobian, fitted to the dictionary's words."""

    n_components: int | None = setting(None, "work in the top this many principal directions of the words "
                                              "(None: the full feature space)", _integer(1, optional=True))
    damping: float = setting(0.0, "relative Levenberg damping of the pseudo-inverse (0: plain pseudo-inverse)",
                             _number(0.0))


@dataclass(frozen=True)
class BroydenUpdate(_Group):
    """The Broyden servo's online correction of its Jacobian."""

    gamma: float = setting(0.5, "the rate of each Broyden correction", _number(0.0, 1.0, low_open=True))


@dataclass(frozen=True)
class Meeting(_Group):
    """Where and how fast the hand-meeting servo brings the robot's grippers to the person's hands."""

    gain: float = setting(10.0, "λ in 1/s: v = λ (target - r), saturated to the largest step",
                          _number(0.0, low_open=True))
    reach: float = setting(0.02, "the target lies this far (metres) past the hands' fingertips, along the "
                                 "line from each gripper to its hand at the episode's first sight of them", _number())
    drop: float = setting(0.007, "the target lies this far (metres) below the fingertips", _number())
    lead: float = setting(0.0, "seconds of the hands' estimated velocity added to the target (anticipates the "
                               "person's pace; 0: off)", _number(0.0))


class SettingGroups:
    """Flat setting names over the groups (the dataclass fields) of a settings class."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            kind = _group_types(type(self))[f.name]
            if not isinstance(getattr(self, f.name), kind):
                raise ValueError(f"{f.name} must be a {kind.__name__}, got {getattr(self, f.name)!r}")

    @classmethod
    def settings(cls) -> tuple[Setting, ...]:
        """Every setting of this class, in declaration order, with the defaults of this class."""
        base = cls()
        out = []
        for g in dataclasses.fields(cls):
            group = getattr(base, g.name)
            for f in dataclasses.fields(group):
                out.append(Setting(f.name, type(group).__name__, getattr(group, f.name), f.metadata["meaning"],
                                   f.metadata["rule"]))
        return tuple(out)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The flat setting names."""
        return tuple(s.name for s in cls.settings())

    @classmethod
    def from_values(cls, values: Mapping[str, Any] | None = None, **more: Any) -> "SettingGroups":
        """Settings from flat names (``gain=4, stall_speed=0.5``); the others keep their defaults."""
        return cls().replace(**{**(values or {}), **more})

    def replace(self, **values: Any) -> "SettingGroups":
        """A copy with the named settings changed; ValueError for a name this class has not."""
        known = {s.name: s.group for s in self.settings()}
        unknown = [k for k in values if k not in known]
        if unknown:
            hints = {k: difflib.get_close_matches(k, known, n=1) for k in unknown}
            said = ", ".join(f"{k!r}" + (f" (did you mean {h[0]!r}?)" if h else "") for k, h in hints.items())
            raise ValueError(f"{type(self).__name__} has no setting {said}; it has {list(known)}")
        changes = {}
        for g in dataclasses.fields(self):
            group = getattr(self, g.name)
            mine = {k: v for k, v in values.items() if k in {f.name for f in dataclasses.fields(group)}}
            if mine:
                changes[g.name] = dataclasses.replace(group, **mine)
        return dataclasses.replace(self, **changes)

    def values(self) -> dict[str, Any]:
        """Every setting by its flat name."""
        return {f.name: getattr(getattr(self, g.name), f.name)
                for g in dataclasses.fields(self) for f in dataclasses.fields(getattr(self, g.name))}


@dataclass(frozen=True)
class ServoSettings(SettingGroups):
    """The settings every feature servo has: action shaping, the goal schedule and the final approach."""

    action: ActionShaping = field(default_factory=ActionShaping)
    schedule: GoalSchedule = field(default_factory=GoalSchedule)
    approach: FinalApproach = field(default_factory=FinalApproach)

    def check_for(self, goal_mode: str, n_dof: int) -> None:
        """ValueError where a setting does not fit the servo's goal mode or degrees of freedom."""
        if self.action.keep_separation and n_dof != 6:
            raise ValueError(f"keep_separation keeps the distance of two 3-D grippers (n_dof=6), got n_dof={n_dof}")
        if self.schedule.set_choice_rows is not None and goal_mode != "set":
            raise ValueError(f"set_choice_rows chooses among the goals of a set: it needs goal_mode='set', got "
                             f"goal_mode={goal_mode!r}")
        if self.approach.approach_error is not None and goal_mode != "sequence":
            raise ValueError(f"approach_error (the final approach on the last goal of a sequence) needs "
                             f"goal_mode='sequence', got goal_mode={goal_mode!r}")


def _group_types(cls: type) -> dict[str, type]:
    """Field name -> group class of a settings class (from its default instance)."""
    return {f.name: type(f.default_factory()) for f in dataclasses.fields(cls)}


@dataclass(frozen=True)
class HowSettings(ServoSettings):
    """The dictionary servo's settings (:class:`how_policy.policy.DictionaryServoPolicy`)."""

    coding: Coding = field(default_factory=Coding)
    pose: PoseWords = field(default_factory=PoseWords)

    def check_for(self, goal_mode: str, n_dof: int) -> None:
        super().check_for(goal_mode, n_dof)
        if self.pose.pose_words is not None:
            if self.approach.approach_error is None:
                raise ValueError("pose_words codes the final approach: set approach_error (e.g. 0.6) with "
                                 "goal_mode='sequence', or pass pose_words=None")
            if n_dof % 3:
                raise ValueError(f"pose_words moves 3-D grippers (n_dof a multiple of 3), got n_dof={n_dof}")


@dataclass(frozen=True)
class InteractionSettings(ServoSettings):
    """The interaction-matrix servo's settings (:class:`how_policy.baselines.InteractionMatrixServo`)."""

    jacobian: JacobianFit = field(default_factory=JacobianFit)


def _broyden_fit() -> JacobianFit:
    return JacobianFit(n_components=32, damping=1e-3)


@dataclass(frozen=True)
class BroydenSettings(ServoSettings):
    """The Broyden servo's settings (:class:`how_policy.baselines.BroydenServo`): its fit works in 32
    principal directions with relative damping 1e-3 by default."""

    jacobian: JacobianFit = field(default_factory=_broyden_fit)
    update: BroydenUpdate = field(default_factory=BroydenUpdate)


@dataclass(frozen=True)
class MeetingSettings(SettingGroups):
    """The hand-meeting servo's settings (:class:`how_policy.meeting.HandMeetingServo`)."""

    meeting: Meeting = field(default_factory=Meeting)


def settings_table(classes: Sequence[type[SettingGroups]] = (HowSettings, InteractionSettings, BroydenSettings)) \
        -> str:
    """A markdown table of every setting of ``classes``: name, group, default per class, allowed values,
    meaning."""
    rows: dict[str, tuple[Setting, dict[str, Any]]] = {}
    for cls in classes:
        for s in cls.settings():
            rows.setdefault(s.name, (s, {}))[1][cls.__name__] = s.default
    heads = ["setting", "group", *[f"{c.__name__} default" for c in classes], "allowed", "meaning"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for name, (s, defaults) in rows.items():
        cells = [f"`{name}`", s.group, *[f"`{defaults[c.__name__]!r}`" if c.__name__ in defaults else "-"
                                         for c in classes], s.rule.allowed(), s.meaning.replace("|", "\\|")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
