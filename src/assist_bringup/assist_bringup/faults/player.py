"""The player: the session's inputs published from the test process, with one fault at a time.

One rclpy node per input, so an upstream can be destroyed and created again (a restart);
the session's :mod:`world <.worlds>` gives the good data and closes the loops. Every
stream is published at its rate from the player's own thread; a fault (:meth:`Player.inject`)
corrupts the stream's samples for its window (:func:`.kinds.corrupt`), stops it (stale,
restart), or floods it from a thread of its own (storm, up to ``STORM_HZ`` messages/s).
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from .catalog import Input, Session
from .kinds import HEADERLESS, FaultContext, Sample, corrupt
from .windows import STORM_HZ, now_s


@dataclass
class Fault:
    kind: str
    t_set: float
    t_end: float
    first_bad: float | None = None
    last_good: float | None = None
    last_good_sample: Sample | None = None
    published: int = 0


class _Stream:
    def __init__(self, inp: Input):
        self.inp = inp
        self.node = None
        self.pub = None
        self.next_due = 0.0
        self.fault: Fault | None = None
        self.last_good: float | None = None
        self.last_good_sample: Sample | None = None
        self.storm: threading.Thread | None = None


class Player:
    """Publishes the session's inputs at their rates from its own thread, with the active
    fault applied (storms from a thread of their own)."""

    def __init__(self, ctx, session: Session, world, fault_ctx_upper: tuple[float, ...]):
        from .messages import MSG_TYPES, QOS
        self.ctx, self.session, self.world = ctx, session, world
        self.types, self.qos = MSG_TYPES, QOS
        self.upper = fault_ctx_upper
        self.streams = {i.name: _Stream(i) for i in session.inputs}
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._serial = 0
        for st in self.streams.values():
            if st.inp.play:
                self._create(st)
        self.thread = threading.Thread(target=self._run, name='fault-player', daemon=True)
        self.thread.start()

    # -- publishers --------------------------------------------------------------------
    def _create(self, st: _Stream) -> None:
        import rclpy
        self._serial += 1
        st.node = rclpy.create_node(f'fault_source_{st.inp.name}_{self._serial}', context=self.ctx)
        st.pub = st.node.create_publisher(self.types[st.inp.shape], st.inp.topic, self.qos[st.inp.qos])
        if st.inp.shape == 'program':            # latched, sent on change: the program runs
            self._publish(st, self.world.sample(st.inp.name, now_s()))

    def _destroy(self, st: _Stream) -> None:
        if st.node is not None:
            st.node.destroy_node()
        st.node = st.pub = None

    def _publish(self, st: _Stream, s: Sample) -> None:
        from .messages import to_msg
        if st.pub is not None:
            st.pub.publish(to_msg(st.inp.shape, s))

    def publish_start(self, t0: float) -> None:
        """The task start of a new run of the node (latched, kept for late joiners)."""
        with self.lock:
            st = self.streams.get('start')
            if st is not None and st.inp.play:
                if st.node is None:
                    self._create(st)
                self._publish(st, Sample(t0, 'world'))

    # -- faults ------------------------------------------------------------------------
    def inject(self, name: str, kind: str, duration: float) -> Fault:
        now = now_s()
        with self.lock:
            st = self.streams[name]
            f = Fault(kind, now, now + duration, last_good=st.last_good, last_good_sample=st.last_good_sample)
            st.fault = f
            if st.inp.shape == 'start':
                self._start_fault(st, f)
            elif st.inp.shape == 'program' and kind == 'program_stopped':
                self._publish(st, corrupt(kind, 'program', self.world.sample(name, now), FaultContext(now)))
                f.first_bad = now
            elif kind == 'storm':
                if st.node is None:
                    self._create(st)
                st.storm = threading.Thread(target=self._storm, args=(st, f), daemon=True)
                st.storm.start()
            elif kind == 'restart':
                self._destroy(st)
        return f

    def _start_fault(self, st: _Stream, f: Fault) -> None:
        if f.kind == 'restart':          # the upstream comes back and starts the task again
            self._destroy(st)
            self._create(st)
            self._publish(st, Sample(now_s(), 'world'))
            f.first_bad = now_s()
        else:
            if st.node is None:
                self._create(st)
            st.storm = threading.Thread(target=self._storm, args=(st, f), daemon=True)
            st.storm.start()

    def _storm(self, st: _Stream, f: Fault) -> None:
        """Good samples as fast as they go (up to STORM_HZ): the message is built from the
        world every 5 ms and re-stamped with the current time for every publish."""
        from assist_common.ros_msgs import to_time
        from .messages import to_msg
        t0 = now_s()
        f.first_bad = t0
        n, msg, built = 0, None, -1.0
        shape = st.inp.shape
        while not self._stop.is_set():
            now = now_s()
            if now >= f.t_end or st.pub is None:
                break
            if msg is None or now - built > 0.005:
                s = Sample(now, 'world') if shape == 'start' else self.world.sample(st.inp.name, now)
                msg, built = to_msg(shape, s), now
            elif shape == 'start':
                msg.stamp = to_time(now)
            elif shape not in HEADERLESS:
                msg.header.stamp = to_time(now)
            try:
                st.pub.publish(msg)
            except Exception:      # the context is going down
                break
            n += 1
            if n > (now - t0) * STORM_HZ:
                time.sleep(0.0002)
        f.published = n

    def _end_fault(self, st: _Stream, f: Fault) -> None:
        st.fault = None
        if st.storm is not None:
            st.storm.join(2.0)
            st.storm = None
        if st.inp.shape == 'program' and f.kind == 'program_stopped':
            self._publish(st, self.world.sample(st.inp.name, now_s()))     # runs again
        if not st.inp.play:
            self._destroy(st)          # a foreign publisher lives only as long as its fault
        elif f.kind == 'restart' and st.inp.shape != 'start':
            self._create(st)           # the upstream is back

    # -- the loop ----------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.is_set():
            now = now_s()
            try:
                self.world.advance(now)
                next_due = now + 0.005
                with self.lock:
                    for st in self.streams.values():
                        f = st.fault
                        if f is not None and now >= f.t_end:
                            self._end_fault(st, f)
                            f = None
                        if st.inp.shape == 'start' or st.inp.rate_hz <= 0 or not st.inp.play:
                            continue
                        if now >= st.next_due:
                            period = 1.0 / st.inp.rate_hz
                            st.next_due = max(st.next_due + period, now + 0.5 * period)
                            self._tick(st, f, now)
                        next_due = min(next_due, st.next_due)
            except Exception:
                if self._stop.is_set() or not self.ctx.ok():
                    break
                raise
            time.sleep(max(0.0, min(next_due - now_s(), 0.005)))

    def _tick(self, st: _Stream, f: Fault | None, now: float) -> None:
        good = self.world.sample(st.inp.name, now)
        if f is None:
            self._publish(st, good)
            st.last_good, st.last_good_sample = now, good
            return
        if f.kind in ('storm', 'restart'):
            return
        s = corrupt(f.kind, st.inp.shape, good, FaultContext(f.t_set, self.upper))
        if s is None:
            return
        self._publish(st, s)
        f.published += 1
        if f.first_bad is None:
            f.first_bad = now

    def stop(self) -> None:
        self._stop.set()
        self.thread.join(3.0)
        with self.lock:
            for st in self.streams.values():
                if st.storm is not None:
                    st.storm.join(2.0)
                self._destroy(st)
