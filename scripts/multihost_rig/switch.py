"""The rig's bridge: an Ethernet switch in this process joining one TAP device per host, with
netem's link faults (added one-way delay, random loss, a host cut off) done here.

Why not the kernel's bridge and `tc netem`: kernels built without sch_netem (CONFIG_NET_SCH_NETEM,
as this project's CI machines) cannot add delay or loss at all; /dev/net/tun is everywhere. Each
host's eth0 is a TAP device whose file descriptor this switch holds, so every frame between two
hosts passes here exactly once: a delay of D ms on the switch is D ms one way between any two
hosts, a loss of p drops each frame with probability p (seeded: the same frames are dropped for
the same traffic), a cut host neither sends nor receives. The devices vanish with this process.
Frames are forwarded in order (one FIFO: the delay is the same for every frame).
"""

from __future__ import annotations

import fcntl
import os
import random
import selectors
import struct
import threading
import time
from collections import deque

TUNSETIFF = 0x400454CA
IFF_TAP, IFF_NO_PI = 0x0002, 0x1000
FRAME_MAX_BYTES = 65536
BROADCAST_BIT = 0x01  # of a destination MAC's first byte: broadcast or multicast


def open_tap(name: str) -> int:
    """A new TAP device `name` (no packet-information header), non-blocking; its file descriptor."""
    fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
    fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", name.encode(), IFF_TAP | IFF_NO_PI))
    return fd


class Switch:
    """A learning switch over the TAP devices `ports` (host name -> fd), in a thread of its own."""

    def __init__(self, ports: dict[str, int], seed: int = 0):
        self.ports = ports
        self.delay_s = 0.0
        self.loss = 0.0
        self.cut: set[str] = set()  # hosts that neither send nor receive
        self.counts = {"forwarded": 0, "dropped_loss": 0, "dropped_cut": 0}
        self._random = random.Random(seed)
        self._where: dict[bytes, str] = {}  # MAC -> host it was last seen from
        self._queue: deque[tuple[float, str, bytes]] = deque()  # (due, destination host, frame)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._wake_r, self._wake_w = os.pipe()
        self._thread = threading.Thread(target=self._run, name="multihost-switch", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        os.write(self._wake_w, b"x")
        self._thread.join(timeout=5)
        for fd in (*self.ports.values(), self._wake_r, self._wake_w):
            os.close(fd)

    def set_link(self, delay_ms: float = 0.0, loss_percent: float = 0.0) -> None:
        """Added one-way delay (ms) and loss (%) for every frame from now on."""
        with self._lock:
            self.delay_s, self.loss = delay_ms / 1000.0, loss_percent / 100.0
        os.write(self._wake_w, b"x")

    def set_cut(self, host: str, cut: bool) -> None:
        with self._lock:
            (self.cut.add if cut else self.cut.discard)(host)

    def _run(self) -> None:
        selector = selectors.DefaultSelector()
        for host, fd in self.ports.items():
            selector.register(fd, selectors.EVENT_READ, host)
        selector.register(self._wake_r, selectors.EVENT_READ, None)
        while not self._stop.is_set():
            timeout = max(0.0, self._queue[0][0] - time.monotonic()) if self._queue else None
            for key, _ in selector.select(timeout):
                if key.data is None:
                    os.read(self._wake_r, 4096)
                    continue
                self._read(key.data, key.fd)
            self._deliver_due()
        selector.close()

    def _read(self, host: str, fd: int) -> None:
        while True:
            try:
                frame = os.read(fd, FRAME_MAX_BYTES)
            except BlockingIOError:
                return
            if len(frame) < 14:
                continue
            with self._lock:
                delay_s, loss, cut = self.delay_s, self.loss, set(self.cut)
            self._where[frame[6:12]] = host
            if host in cut:
                self.counts["dropped_cut"] += 1
                continue
            if loss and self._random.random() < loss:
                self.counts["dropped_loss"] += 1
                continue
            due = time.monotonic() + delay_s
            destination = frame[0:6]
            known = None if destination[0] & BROADCAST_BIT else self._where.get(destination)
            for target in ([known] if known else [h for h in self.ports if h != host]):
                if target not in cut:
                    self._queue.append((due, target, frame))

    def _deliver_due(self) -> None:
        now = time.monotonic()
        while self._queue and self._queue[0][0] <= now:
            _, target, frame = self._queue.popleft()
            try:
                os.write(self.ports[target], frame)
                self.counts["forwarded"] += 1
            except (BlockingIOError, OSError):  # a full or gone device: lost, as on a real link
                self.counts["dropped_loss"] += 1
