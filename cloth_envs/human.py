"""The scripted human partner of the human-in-the-loop tasks.

A person holds part of the cloth with one or two hands (mocap grippers of kind ``"hand"``, see
:func:`cloth_envs.scene.human_hand`) and moves it at their own pace. :class:`ScriptedHuman`
draws, per episode and from its own seeded generator, which of the task's intentions it follows
(and whether it changes its mind half-way), its pace, pauses, an amplitude scale and a small
tremor, and turns them into a smooth trajectory of hand targets, one per control step.

A user may replace it by any callable ``human(t, state, rng) -> (n_hands, 3) targets``: ``t`` is the
control step about to run (0 at the first ``env.step``), ``state`` a :class:`HumanState`, ``rng`` a
generator seeded from the env's seed. The env validates what it returns.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from cloth_envs.validation import check_nonnegative, check_positive


@dataclass(frozen=True)
class Intention:
    """One thing the person may do: hand offsets (from where the hands start) to pass through.

    :param name: a label, e.g. ``"meet_middle"``.
    :param keyframes: a sequence of (n_hands, 3) offsets in metres, visited in order; the last one
        is where the hands end.
    """

    name: str
    keyframes: tuple[np.ndarray, ...]

    def __post_init__(self) -> None:
        frames = tuple(np.asarray(k, dtype=np.float64) for k in self.keyframes)
        if not frames or any(f.ndim != 2 or f.shape[1] != 3 or f.shape != frames[0].shape for f in frames):
            raise ValueError(f"intention {self.name!r}: keyframes must be one or more (n_hands, 3) arrays")
        object.__setattr__(self, "keyframes", frames)

    @property
    def final_offset(self) -> np.ndarray:
        return self.keyframes[-1]


@dataclass(frozen=True)
class HumanState:
    """What a human policy is told each step.

    :param step: the control step about to run.
    :param time: ``step * dt``, seconds.
    :param dt: control period, seconds.
    :param hand_positions: (n_hands, 3) where the hands are now.
    :param start_positions: (n_hands, 3) where they were at reset.
    """

    step: int
    time: float
    dt: float
    hand_positions: np.ndarray
    start_positions: np.ndarray


HumanPolicy = Callable[[int, HumanState, np.random.Generator], np.ndarray]


def _min_jerk(s: np.ndarray | float) -> np.ndarray | float:
    """Minimum-jerk time scaling on [0, 1] (zero velocity and acceleration at both ends)."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


@dataclass(frozen=True)
class _Segment:
    t0: float
    t1: float
    start: np.ndarray
    end: np.ndarray


class ScriptedHuman:
    """A seeded, smooth, randomised human hand trajectory (see the module docstring).

    :param intentions: what the person may do; one is drawn uniformly per episode.
    :param dt: control period, seconds.
    :param speed: pace multiplier (``human_speed``): 2 moves twice as fast.
    :param noise: tremor multiplier (``human_noise``): 1 is a tremor of about ``tremor`` metres.
    :param segment_time: (low, high) seconds per keyframe segment at speed 1.
    :param start_delay: (low, high) seconds before the hands start moving.
    :param pause_probability: chance of a pause before each segment.
    :param pause_time: (low, high) seconds of a pause.
    :param switch_probability: chance that the person changes intention part-way.
    :param amplitude: (low, high) scale applied to the intention's offsets.
    :param tremor: tremor amplitude at ``noise=1``, metres.
    :param clip: optional (low, high) box the targets are kept in.
    :param amplitude_scale: multiplies the drawn amplitude (``human_amplitude``: how far the person moves).
    :param tug: multiplies each offset's component toward the person (``human_tug``: how hard they pull).
    :param pull_direction: (x, y) direction on the table toward the person (the component ``tug`` scales).
    """

    def __init__(self, intentions: Sequence[Intention], dt: float, speed: float = 1.0, noise: float = 1.0, *,
                 segment_time: tuple[float, float] = (1.2, 2.4), start_delay: tuple[float, float] = (0.0, 1.0),
                 pause_probability: float = 0.35, pause_time: tuple[float, float] = (0.3, 1.2),
                 switch_probability: float = 0.3, amplitude: tuple[float, float] = (0.85, 1.15),
                 tremor: float = 0.0015, clip: tuple[Sequence[float], Sequence[float]] | None = None,
                 amplitude_scale: float = 1.0, tug: float = 1.0, pull_direction: Sequence[float] = (0.0, 1.0)) -> None:
        if not intentions:
            raise ValueError("ScriptedHuman needs at least one intention")
        self.intentions = tuple(intentions)
        self.dt = float(dt)
        self.speed = check_positive("human_speed", speed)
        self.noise = check_nonnegative("human_noise", noise)
        self.segment_time = segment_time
        self.start_delay = start_delay
        self.pause_probability = pause_probability
        self.pause_time = pause_time
        self.switch_probability = switch_probability if len(self.intentions) > 1 else 0.0
        self.amplitude_range = amplitude
        self.amplitude_scale = check_positive("human_amplitude", amplitude_scale)
        self.tug = check_positive("human_tug", tug)
        d = np.asarray(pull_direction, np.float64)
        self.pull_direction = np.append(d / np.linalg.norm(d), 0.0)
        self.tremor = tremor
        self.clip = None if clip is None else (np.asarray(clip[0], np.float64), np.asarray(clip[1], np.float64))
        self.start_positions = np.zeros_like(self.intentions[0].final_offset)
        self.intention_index = 0
        self.first_intention_index = 0
        self.amplitude = 1.0
        self._segments: list[_Segment] = []
        self._tremor_freq = np.zeros((0,))
        self._tremor_phase = np.zeros((0,))

    @property
    def intention(self) -> Intention:
        """The intention the person ends up following (privileged)."""
        return self.intentions[self.intention_index]

    def reset(self, rng: np.random.Generator, start_positions: np.ndarray) -> None:
        """Draw this episode's behaviour; the hands start at ``start_positions`` (n_hands, 3)."""
        start = np.asarray(start_positions, dtype=np.float64)
        if start.shape != self.intentions[0].final_offset.shape:
            raise ValueError(f"start_positions must have shape {self.intentions[0].final_offset.shape}, "
                             f"got {start.shape}")
        self.start_positions = start.copy()
        self.amplitude = float(rng.uniform(*self.amplitude_range)) * self.amplitude_scale
        first = int(rng.integers(len(self.intentions)))
        final = first
        switch = rng.random() < self.switch_probability
        if switch:
            final = int((first + 1 + rng.integers(len(self.intentions) - 1)) % len(self.intentions))
        self.first_intention_index, self.intention_index = first, final
        t = float(rng.uniform(*self.start_delay)) / self.speed
        here = start.copy()
        points: list[np.ndarray] = []
        if switch:  # start toward the first intention, then change one's mind
            first_offset = self._tugged(self.intentions[first].keyframes[0])
            points.append(start + self.amplitude * rng.uniform(0.3, 0.7) * first_offset)
        points += [start + self.amplitude * self._tugged(k) for k in self.intentions[final].keyframes]
        segments = []
        for point in points:
            if rng.random() < self.pause_probability:
                t += float(rng.uniform(*self.pause_time)) / self.speed
            duration = float(rng.uniform(*self.segment_time)) / self.speed
            segments.append(_Segment(t, t + duration, here, self._clip(point)))
            here, t = segments[-1].end, t + duration
        self._segments = segments
        self._tremor_freq = rng.uniform(0.6, 2.0, (2, *start.shape))  # Hz, two sinusoids per axis
        self._tremor_phase = rng.uniform(0.0, 2 * np.pi, (2, *start.shape))

    def _tugged(self, offset: np.ndarray) -> np.ndarray:
        """``offset`` (n_hands, 3) with its component toward the person scaled by ``tug``."""
        if self.tug == 1.0:
            return offset
        toward = np.maximum(offset @ self.pull_direction, 0.0)
        return offset + (self.tug - 1.0) * toward[:, None] * self.pull_direction

    _EPISODE_FIELDS = ("start_positions", "intention_index", "first_intention_index", "amplitude", "_segments",
                       "_tremor_freq", "_tremor_phase")

    def episode_state(self) -> dict:
        """What :meth:`reset` drew (for an env's ``get_state``)."""
        return {name: copy.deepcopy(getattr(self, name)) for name in self._EPISODE_FIELDS}

    def restore(self, state: dict) -> None:
        """Put back an :meth:`episode_state`."""
        for name in self._EPISODE_FIELDS:
            setattr(self, name, copy.deepcopy(state[name]))

    def _clip(self, points: np.ndarray) -> np.ndarray:
        return points if self.clip is None else np.clip(points, self.clip[0], self.clip[1])

    def nominal_targets(self, step: int) -> np.ndarray:
        """Hand targets at the end of control step ``step`` without tremor."""
        tau = (step + 1) * self.dt
        position = self.start_positions
        for seg in self._segments:
            if tau < seg.t0:
                break
            s = (tau - seg.t0) / (seg.t1 - seg.t0)
            position = seg.start + (seg.end - seg.start) * _min_jerk(s)
        return position.copy()

    def targets(self, step: int) -> np.ndarray:
        """(n_hands, 3) hand targets at the end of control step ``step`` (smooth, with tremor)."""
        tau = (step + 1) * self.dt
        shake = np.sin(2 * np.pi * self._tremor_freq * tau + self._tremor_phase).sum(axis=0) / 2
        # Tremor fades in over the first second so the hands start exactly where they hold the cloth.
        shake *= self.tremor * self.noise * min(tau, 1.0)
        return self._clip(self.nominal_targets(step) + shake)

    def __call__(self, step: int, state: HumanState, rng: np.random.Generator) -> np.ndarray:
        return self.targets(step)
