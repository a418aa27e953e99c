"""
The simulator's lockstep bookkeeping (ROS-free): which command answers the tick, who is silent.

``sim_node`` owns the clock. Tick k + 1 is computed only once every *live* USV's guidance has
answered tick k, i.e. sent a command stamped exactly t_k (the stamp check: a command for another
tick is never applied, whatever its contents; of two commands for the tick, the first). A USV that
has not answered within ``command_timeout_s`` of wall time since the tick was published
(``startup_timeout_s`` for tick 0) is marked silent: lockstep stops waiting for it and it gets
:data:`usv_sim.sim.world.FAILSAFE` each tick. Any finite command from a silent USV, whatever its
stamp, re-admits it at once (chosen so: a node that fell behind answers a past tick, and requiring
the current stamp of a node the clock no longer waits for would never let it catch up); from then
on lockstep waits for it again, and its next answer stamped with the current tick is applied.

With ``on_missing='pause'`` (an experiment's choice, beyond the paper) a silent USV is never
failsafed: lockstep keeps waiting for it, however long, and the run goes on exactly as if the
node had answered at once when it does (a frozen process, a link outage); :meth:`silence` then
only reports who is overdue, for the simulator's warnings.

A command stamped :data:`usv_msgs_py.domain.STOP_STAMP_NS` (a guidance node stopping its USV
because its own inputs stopped) answers no tick and re-admits no one; paced mode applies it as
the USV's latest command.

Paced mode (no lockstep) applies each USV's latest command while it is at most
``command_timeout_s`` old (wall time), the failsafe otherwise.

All times are wall-clock seconds from one monotonic clock; nothing here reads a clock itself,
so the rules are unit-tested with plain numbers.
"""

from typing import Dict, Iterable, List, Optional, Tuple

from usv_msgs_py.domain import Command, STOP_STAMP_NS
from usv_sim.sim.world import FAILSAFE

ON_MISSING = ('failsafe', 'pause')
"""What lockstep does about a USV silent for ``command_timeout_s``: failsafe it, or wait."""


class Lockstep:
    """
    Commands of the current tick, liveness and failsafe counts of a team.

    :ivar live: by USV id, False while the USV is silent (failsafed).
    :ivar failsafe_ticks: by USV id, how many ticks got the failsafe command.
    :ivar held_ticks: by USV id, how many paced ticks applied a held command: one that answers
        an earlier tick than the current one (the answer to the latest inputs was late or lost).
    :ivar stamp_ns: the stamp of the current tick t_k [ns].
    :ivar tick: the current tick k.
    :ivar answered_ns: by USV id, the newest tick stamp [ns] of any command received from it
        (a stop, :data:`usv_msgs_py.domain.STOP_STAMP_NS`, answers no tick and is not counted);
        absent for a USV never heard. The recorder waits for these answers before it closes the
        bag: what reached the simulator reached the base station, so the bag must hold it too.
    """

    def __init__(self, usv_ids: Iterable[int], command_timeout_s: float,
                 startup_timeout_s: float, on_missing: str = 'failsafe',
                 min_period_s: float = 0.0) -> None:
        """
        Start before tick 0, every USV live.

        :param usv_ids: the team's ids.
        :param command_timeout_s: wall time a live USV may take to answer a tick k >= 1 [s].
        :param startup_timeout_s: the same for tick 0 (nodes may still be starting) [s].
        :param on_missing: ``failsafe`` (the default: stop waiting, failsafe the silent USV) or
            ``pause`` (wait for it).
        :param min_period_s: the least wall time from one tick to the next [s] (0: none; the
            simulator's ``max_real_time_factor``: dt / it).
        :raises ValueError: no USV, a repeated id, a timeout <= 0, or an unknown ``on_missing``.
        """
        self.ids: List[int] = list(usv_ids)
        if not self.ids or len(set(self.ids)) != len(self.ids):
            raise ValueError(f'lockstep needs distinct USV ids, got {self.ids}')
        if not command_timeout_s > 0.0 or not startup_timeout_s > 0.0:
            raise ValueError('lockstep timeouts must be > 0 s')
        if on_missing not in ON_MISSING:
            raise ValueError(f'on_missing must be one of {", ".join(ON_MISSING)}, '
                             f'got {on_missing!r}')
        self.on_missing = on_missing
        self.min_period_s = max(0.0, float(min_period_s))
        self.command_timeout_s = float(command_timeout_s)
        self.startup_timeout_s = float(startup_timeout_s)
        self.live: Dict[int, bool] = dict.fromkeys(self.ids, True)
        self.failsafe_ticks: Dict[int, int] = dict.fromkeys(self.ids, 0)
        self.held_ticks: Dict[int, int] = dict.fromkeys(self.ids, 0)
        self.tick = 0
        self.stamp_ns = 0
        self._tick_wall: Optional[float] = None
        self._commands: Dict[int, Command] = {}
        self._latest: Dict[int, Tuple[Command, float]] = {}
        self.answered_ns: Dict[int, int] = {}

    def start_tick(self, tick: int, stamp_ns: int, now: float) -> None:
        """Record that tick ``tick`` (stamp t_k [ns]) was published at wall time ``now`` [s]."""
        self.tick, self.stamp_ns, self._tick_wall = tick, stamp_ns, now
        self._commands = {}

    def offer(self, usv_id: int, cmd: Command, now: float) -> bool:
        """
        Take one command received at wall time ``now`` [s]; return True if it re-admitted its USV.

        :raises KeyError: ``usv_id`` is not in the team.
        """
        was_live = self.live[usv_id]
        self._latest[usv_id] = (cmd, now)
        if cmd.stamp_ns == STOP_STAMP_NS:
            return False
        self.answered_ns[usv_id] = max(cmd.stamp_ns, self.answered_ns.get(usv_id, cmd.stamp_ns))
        # The first answer for the tick is the one applied: a later one with the same stamp
        # (a guidance node answering a re-sent tick again) is not.
        if cmd.stamp_ns == self.stamp_ns and usv_id not in self._commands:
            self._commands[usv_id] = cmd
        self.live[usv_id] = True
        return not was_live

    def ready(self) -> bool:
        """Return True once every live USV has answered the current tick."""
        return all(i in self._commands for i in self.ids if self.live[i])

    def due(self, now: Optional[float]) -> bool:
        """Return True once ``min_period_s`` has passed since the current tick went out."""
        return now is None or self._tick_wall is None or \
            now - self._tick_wall >= self.min_period_s

    def timeout_s(self) -> float:
        """Return the wall time the current tick waits for an answer [s]."""
        return self.startup_timeout_s if self.tick == 0 else self.command_timeout_s

    def silence(self, now: float) -> List[int]:
        """
        Return every live USV that has not answered in time; failsafe mode marks them silent.

        In pause mode they stay live (lockstep waits for them) and are returned at each call.
        """
        if self._tick_wall is None or now - self._tick_wall <= self.timeout_s():
            return []
        silent = [i for i in self.ids if self.live[i] and i not in self._commands]
        if self.on_missing == 'failsafe':
            for i in silent:
                self.live[i] = False
        return silent

    def waited_s(self, now: float) -> float:
        """Return the wall time since the current tick was published [s] (0 before tick 0)."""
        return 0.0 if self._tick_wall is None else now - self._tick_wall

    def take(self) -> Dict[int, Command]:
        """
        Return the commands to apply at the current tick (lockstep), failsafe where missing.

        Every command carries the current stamp; each failsafe is counted.
        """
        return self._applied(self._commands)

    def take_paced(self, now: float) -> Dict[int, Command]:
        """Return each USV's latest command if at most ``command_timeout_s`` old, else failsafe."""
        fresh = {i: c for i, (c, t) in self._latest.items()
                 if now - t <= self.command_timeout_s}
        for i, c in fresh.items():
            if c.stamp_ns < self.stamp_ns:
                self.held_ticks[i] += 1
        return self._applied(fresh)

    def _applied(self, commands: Dict[int, Command]) -> Dict[int, Command]:
        applied = {}
        for i in self.ids:
            cmd = commands.get(i)
            if cmd is None:
                self.failsafe_ticks[i] += 1
                cmd = FAILSAFE
            applied[i] = Command(cmd.speed, cmd.yaw_rate, self.stamp_ns)
        self._commands = {}
        return applied
