"""How the person is 'measured': sample times, white noise, dropouts and delay.

Sample k of a stream is taken at t_k = k / rate_hz (task time, s) and stamped t_k;
it is published (seen by a subscriber) at t_k + latency_s. It is lost when t_k lies
in a dropout window or, independently with probability ``dropout_prob``, when the
draw u_k ~ U[0, 1) seeded by (seed, 'dropout', k) is below it (every stream of the
sample is lost together: one camera frame). Its noise is drawn from a generator
seeded by (seed, stream, k). So `assist sim` and the human_sim node produce the
very same samples whatever the publish timing.
"""
from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

_DROPOUT_STREAM = zlib.crc32(b'dropout')


@dataclass(frozen=True)
class MeasurementModel:
    """White noise n = sigma * Z (eq. 2.21) and dropout windows [start, start + duration)."""

    rate_hz: float
    noise_std: float = 0.0
    dropouts: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    seed: int = 0
    latency_s: float = 0.0      # s, from a sample's stamp to its publication
    dropout_prob: float = 0.0   # probability that a sample is lost (independent draws)

    def __post_init__(self) -> None:
        if not self.rate_hz > 0:
            raise ValueError(f'rate_hz must be > 0, got {self.rate_hz}')
        if not self.noise_std >= 0:
            raise ValueError(f'noise_std must be >= 0, got {self.noise_std}')
        if not (self.latency_s >= 0 and np.isfinite(self.latency_s)):
            raise ValueError(f'latency_s must be finite and >= 0, got {self.latency_s}')
        if not 0.0 <= self.dropout_prob <= 1.0:
            raise ValueError(f'dropout_prob must be in [0, 1], got {self.dropout_prob}')

    @property
    def period(self) -> float:
        return 1.0 / self.rate_hz

    def sample_time(self, k: int) -> float:
        return k / self.rate_hz

    def samples_until(self, t: float) -> int:
        """Number of samples taken in [0, t] (sample 0 at t = 0)."""
        return int(np.floor(t * self.rate_hz + 1e-9)) + 1 if t >= 0 else 0

    def publish_time(self, k: int) -> float:
        """Task time [s] at which sample k is published: t_k + latency_s."""
        return self.sample_time(k) + self.latency_s

    def dropped(self, k: int) -> bool:
        """Sample k is lost: in a dropout window, or its random draw fell below dropout_prob."""
        tk = self.sample_time(k)
        if any(start - 1e-9 <= tk < start + dur - 1e-9 for start, dur in self.dropouts):
            return True
        if self.dropout_prob <= 0.0:
            return False
        rng = np.random.default_rng([self.seed, _DROPOUT_STREAM, k])
        return bool(rng.random() < self.dropout_prob)

    def noise(self, stream: str, k: int, size: int = 3) -> np.ndarray:
        """Noise vector of sample k of ``stream`` (deterministic)."""
        if self.noise_std == 0.0:
            return np.zeros(size)
        rng = np.random.default_rng([self.seed, zlib.crc32(stream.encode()), k])
        return self.noise_std * rng.standard_normal(size)      # n(k) = σ·Z(k), eq. 2.21


def dropout_windows(windows: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """Validate ``[[start_s, duration_s], ...]`` into a tuple of pairs."""
    out = []
    for w in windows:
        start, dur = float(w[0]), float(w[1])
        if start < 0 or dur < 0:
            raise ValueError(f'dropout window {list(w)} must have start >= 0 and duration >= 0')
        out.append((start, dur))
    return tuple(out)
