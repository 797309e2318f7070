"""How the person is 'measured': sample times, white noise, dropouts and delay.

Sample k of a stream is taken at t_k = k / rate_hz (task time, s) and stamped t_k;
it is published (seen by a subscriber) at t_k + latency_s. It is lost when t_k lies
in a dropout window or, independently with probability ``dropout_prob``, when the
draw u_k ~ U[0, 1) is below it (every stream of the sample is lost together: one
camera frame). Its noise is n_k = sigma * Z_k, Z_k ~ N(0, I).

Draws come in blocks of :data:`BLOCK` samples: block j of a stream is drawn at once from
the generator seeded by (seed, stream, size, j) (``'dropout'`` for the losses), so sample k
is row k mod BLOCK of block k div BLOCK. It depends only on (seed, stream, k) — not on the
order or timing in which samples are asked for — so `assist sim` and the human_sim node
produce the very same samples whatever the publish timing, at one generator per
:data:`BLOCK` samples instead of one per sample (building a generator costs ~20 µs, which
was most of a feeding trial's CPU). Blocks are cached per model (a few per stream).
"""
from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

_DROPOUT_STREAM = zlib.crc32(b'dropout')
#: Samples drawn per generator (a 30 Hz stream: one generator per 8.5 s).
BLOCK = 256


@dataclass(frozen=True)
class MeasurementModel:
    """White noise n = sigma * Z (eq. 2.21) and dropout windows [start, start + duration)."""

    rate_hz: float
    noise_std: float = 0.0
    dropouts: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    seed: int = 0
    latency_s: float = 0.0      # s, from a sample's stamp to its publication
    dropout_prob: float = 0.0   # probability that a sample is lost (independent draws)
    _blocks: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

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
        return bool(self._block(_DROPOUT_STREAM, 0, k)[k % BLOCK] < self.dropout_prob)

    def noise(self, stream: str, k: int, size: int = 3) -> np.ndarray:
        """Noise vector of sample k of ``stream`` (deterministic, see the module doc)."""
        if self.noise_std == 0.0:
            return np.zeros(size)
        z = self._block(zlib.crc32(stream.encode()), size, k)[k % BLOCK]
        return self.noise_std * z                             # n(k) = σ·Z(k), eq. 2.21

    def _block(self, stream: int, size: int, k: int) -> np.ndarray:
        """The block of draws holding sample k: (BLOCK,) uniforms (size 0) or (BLOCK, size)
        standard normals, from the generator of (seed, stream, size, k div BLOCK)."""
        if k < 0:
            raise ValueError(f'sample index must be >= 0, got {k}')
        j = k // BLOCK
        key = (stream, size, j)
        block = self._blocks.get(key)
        if block is None:
            rng = np.random.default_rng([self.seed, stream, size, j])
            block = rng.random(BLOCK) if size == 0 else rng.standard_normal((BLOCK, size))
            if len(self._blocks) > 64:        # a long run: forget the older blocks
                self._blocks.clear()
            self._blocks[key] = block
        return block


def dropout_windows(windows: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """Validate ``[[start_s, duration_s], ...]`` into a tuple of pairs."""
    out = []
    for w in windows:
        start, dur = float(w[0]), float(w[1])
        if start < 0 or dur < 0:
            raise ValueError(f'dropout window {list(w)} must have start >= 0 and duration >= 0')
        out.append((start, dur))
    return tuple(out)
