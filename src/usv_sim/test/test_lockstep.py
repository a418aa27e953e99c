"""The simulator's lockstep rules, with plain wall times: stamp check, silence, re-admission."""

import pytest
from usv_msgs_py.domain import Command
from usv_sim.sim.lockstep import Lockstep
from usv_sim.sim.world import FAILSAFE

T1 = 100_000_000  # stamp of tick 1 [ns]


def team(timeout=1.0, startup=60.0):
    steps = Lockstep([1, 2, 3], timeout, startup)
    steps.start_tick(0, 0, now=0.0)
    return steps


def test_a_tick_waits_for_every_live_usv_and_applies_their_commands():
    steps = team()
    assert not steps.ready()
    assert steps.offer(1, Command(1.0, 0.1, 0), 0.1) is False
    assert steps.offer(2, Command(2.0, 0.2, 0), 0.1) is False
    assert not steps.ready()
    steps.offer(3, Command(3.0, -0.3, 0), 0.2)
    assert steps.ready()
    applied = steps.take()
    assert applied == {1: Command(1.0, 0.1, 0), 2: Command(2.0, 0.2, 0),
                       3: Command(3.0, -0.3, 0)}
    assert steps.failsafe_ticks == {1: 0, 2: 0, 3: 0}


def test_a_command_stamped_for_another_tick_is_never_applied():
    steps = team()
    for i in (1, 2, 3):
        steps.offer(i, Command(1.0, 0.0, 0), 0.5)
    assert steps.take()[2] == Command(1.0, 0.0, 0)
    steps.start_tick(1, T1, now=1.0)
    for i in (1, 2, 3):
        steps.offer(i, Command(5.0, 0.5, 0), 1.1)  # answers tick 0, late
    assert not steps.ready()
    steps.offer(1, Command(1.0, 0.0, T1 + 1), 1.1)  # a stamp of no tick
    assert not steps.ready()
    assert steps.silence(2.5) == [1, 2, 3]
    applied = steps.take()
    assert all(c == Command(FAILSAFE.speed, FAILSAFE.yaw_rate, T1) for c in applied.values())
    assert steps.failsafe_ticks == {1: 1, 2: 1, 3: 1}


def test_silence_after_the_timeout_only_and_the_first_tick_allows_the_startup_timeout():
    steps = team(timeout=1.0, startup=5.0)
    assert steps.timeout_s() == 5.0
    assert steps.silence(4.9) == []
    steps.offer(1, Command(1.0, 0.0, 0), 0.5)
    assert steps.silence(5.01) == [2, 3]
    assert steps.live == {1: True, 2: False, 3: False}
    assert steps.ready()  # no more waiting for the silent ones
    applied = steps.take()
    assert applied[1] == Command(1.0, 0.0, 0)
    assert applied[2] == applied[3] == Command(0.0, 0.0, 0)
    assert steps.failsafe_ticks == {1: 0, 2: 1, 3: 1}
    steps.start_tick(1, T1, now=6.0)
    assert steps.timeout_s() == 1.0
    assert steps.silence(7.0) == []        # exactly the timeout: not yet
    assert steps.silence(7.01) == [1]      # 2 and 3 already silent: reported once


def test_a_silent_usv_is_readmitted_by_any_answer_and_then_waited_for_again():
    steps = team(timeout=1.0)
    steps.offer(1, Command(1.0, 0.0, 0), 0.1)
    steps.offer(3, Command(1.0, 0.0, 0), 0.1)
    steps.silence(61.0)
    steps.take()
    steps.start_tick(1, T1, now=61.0)
    steps.offer(1, Command(1.0, 0.0, T1), 61.1)
    steps.offer(3, Command(1.0, 0.0, T1), 61.1)
    assert steps.ready()  # usv 2 silent: not waited for
    # usv 2 answers tick 0, late: re-admitted, but that command is not applied.
    assert steps.offer(2, Command(9.0, 0.9, 0), 61.2) is True
    assert steps.live[2] and not steps.ready()
    assert steps.offer(2, Command(2.0, 0.2, T1), 61.3) is False
    assert steps.ready()
    applied = steps.take()
    assert applied[2] == Command(2.0, 0.2, T1)
    assert steps.failsafe_ticks == {1: 0, 2: 1, 3: 0}


def test_take_clears_the_tick_and_counts_each_failsafe_once():
    steps = team()
    steps.offer(1, Command(1.0, 0.0, 0), 0.1)
    steps.silence(61.0)
    steps.take()
    assert steps.take() == {i: Command(0.0, 0.0, 0) for i in (1, 2, 3)}
    assert steps.failsafe_ticks == {1: 1, 2: 2, 3: 2}


def test_paced_mode_holds_the_latest_command_for_the_timeout_then_failsafe():
    steps = team(timeout=1.0)
    steps.start_tick(5, 5 * T1, now=10.0)
    steps.offer(1, Command(1.0, 0.1, 3 * T1), 9.5)
    steps.offer(2, Command(2.0, 0.2, 4 * T1), 8.9)
    applied = steps.take_paced(10.0)
    assert applied[1] == Command(1.0, 0.1, 5 * T1)  # restamped with the tick it is applied at
    assert applied[2] == Command(0.0, 0.0, 5 * T1)  # 1.1 s old
    assert applied[3] == Command(0.0, 0.0, 5 * T1)  # never sent
    assert steps.failsafe_ticks == {1: 0, 2: 1, 3: 1}
    assert steps.held_ticks == {1: 1, 2: 0, 3: 0}  # usv_1's answers tick 3, not 5
    assert steps.take_paced(10.5)[1].speed == 1.0   # exactly the timeout: still held
    assert steps.take_paced(10.51)[1].speed == 0.0


def test_bad_teams_and_timeouts_are_refused():
    with pytest.raises(ValueError):
        Lockstep([], 1.0, 1.0)
    with pytest.raises(ValueError):
        Lockstep([1, 1], 1.0, 1.0)
    with pytest.raises(ValueError):
        Lockstep([1], 0.0, 1.0)
    with pytest.raises(ValueError):
        Lockstep([1], 1.0, -1.0)
    with pytest.raises(KeyError):
        team().offer(7, Command(1.0, 0.0, 0), 0.0)


def test_before_tick_0_nothing_is_silent_and_nothing_applied():
    steps = Lockstep([4, 2], 1.0, 60.0)
    assert (steps.tick, steps.stamp_ns) == (0, 0)
    assert steps.live == {4: True, 2: True} and steps.failsafe_ticks == {4: 0, 2: 0}
    assert steps.silence(1e9) == [] and not steps.ready()
    # A command stamped 0 before tick 0 is published answers tick 0 (its stamp is 0).
    steps.offer(4, Command(1.0, 0.0, 0), 0.0)
    steps.offer(2, Command(1.0, 0.0, 0), 0.0)
    assert steps.ready()


def test_refusals_say_why():
    with pytest.raises(ValueError, match=r'distinct USV ids, got \[1, 1\]'):
        Lockstep([1, 1], 1.0, 1.0)
    with pytest.raises(ValueError, match='^lockstep timeouts must be > 0 s$'):
        Lockstep([1], 1.0, 0.0)
    assert Lockstep([1], 0.5, 0.5).timeout_s() == 0.5


def test_pause_waits_for_a_silent_usv_and_never_failsafes():
    from usv_msgs_py.domain import Command
    from usv_sim.sim.lockstep import Lockstep

    steps = Lockstep([1, 2], command_timeout_s=1.0, startup_timeout_s=5.0, on_missing='pause')
    steps.start_tick(3, 300, now=10.0)
    steps.offer(1, Command(1.0, 0.1, 300), now=10.1)
    assert not steps.ready()
    # Overdue is reported at every check, but the USV stays live: lockstep keeps waiting.
    assert steps.silence(now=12.0) == [2] and steps.silence(now=60.0) == [2]
    assert steps.live == {1: True, 2: True} and not steps.ready()
    assert steps.waited_s(now=60.0) == 50.0
    # A late answer for another tick is not this tick's; the right one lets the tick go.
    steps.offer(2, Command(9.0, 9.0, 200), now=61.0)
    assert not steps.ready()
    steps.offer(2, Command(2.0, -0.2, 300), now=62.0)
    assert steps.ready()
    applied = steps.take()
    assert (applied[2].speed, applied[2].yaw_rate, applied[2].stamp_ns) == (2.0, -0.2, 300)
    assert steps.failsafe_ticks == {1: 0, 2: 0}


def test_failsafe_is_the_default_and_unknown_modes_are_refused():
    import pytest
    from usv_sim.sim.lockstep import Lockstep

    steps = Lockstep([1], 1.0, 1.0)
    assert steps.on_missing == 'failsafe'
    steps.start_tick(1, 100, now=0.0)
    assert steps.silence(now=2.0) == [1] and steps.live == {1: False}
    assert steps.silence(now=3.0) == []  # reported once: it is failsafed now
    with pytest.raises(ValueError, match='on_missing must be one of failsafe, pause'):
        Lockstep([1], 1.0, 1.0, on_missing='wait')


def test_the_first_answer_for_a_tick_is_applied_not_a_later_one():
    from usv_msgs_py.domain import Command
    from usv_sim.sim.lockstep import Lockstep

    steps = Lockstep([1], 1.0, 1.0, on_missing='pause')
    steps.start_tick(5, 500, now=0.0)
    steps.offer(1, Command(3.0, 0.3, 500), now=0.1)
    steps.offer(1, Command(0.0, 0.0, 500), now=2.5)  # the node's input watchdog: stop
    assert steps.take()[1].speed == 3.0


def test_a_guidance_stop_command_answers_no_tick_and_readmits_no_one():
    from usv_msgs_py.domain import STOP_STAMP_NS

    steps = team()
    stop = Command(0.0, 0.0, STOP_STAMP_NS)
    assert steps.offer(1, stop, 0.1) is False
    steps.offer(2, Command(2.0, 0.2, 0), 0.1)
    steps.offer(3, Command(3.0, 0.3, 0), 0.1)
    assert not steps.ready()  # usv_1 has not answered tick 0
    steps.offer(1, Command(1.0, 0.1, 0), 0.2)
    assert steps.take()[1] == Command(1.0, 0.1, 0)
    # A silent USV's stop does not re-admit it; paced mode applies it as its latest command.
    steps.start_tick(1, T1, now=1.0)
    steps.offer(2, Command(2.0, 0.2, T1), 1.1)
    steps.offer(3, Command(3.0, 0.3, T1), 1.1)
    assert steps.silence(2.5) == [1] and not steps.live[1]
    assert steps.offer(1, stop, 2.6) is False and not steps.live[1]
    steps.offer(1, Command(5.0, 0.5, T1), 2.7)
    steps.offer(1, stop, 2.8)
    assert steps.take_paced(2.9)[1] == Command(0.0, 0.0, T1)


def test_answered_is_the_newest_tick_each_usv_answered_stops_left_out():
    from usv_msgs_py.domain import STOP_STAMP_NS

    steps = team()
    assert steps.answered_ns == {}
    for i in (1, 2, 3):
        steps.offer(i, Command(1.0, 0.0, 0), 0.1)
    steps.take()
    steps.start_tick(1, T1, now=0.2)
    steps.offer(1, Command(1.0, 0.0, T1), 0.3)
    steps.offer(1, Command(1.0, 0.0, 0), 0.35)  # a late repeat of tick 0: not newer
    steps.offer(2, Command(0.0, 0.0, STOP_STAMP_NS), 0.4)  # a stop answers no tick
    assert steps.answered_ns == {1: T1, 2: 0, 3: 0}


def test_a_capped_tick_is_due_only_its_least_period_after_the_one_before():
    steps = Lockstep([1, 2], 1.0, 60.0, min_period_s=0.05)
    assert steps.due(0.0)  # before tick 0: nothing to wait for
    steps.start_tick(0, 0, now=10.0)
    assert not steps.due(10.049) and steps.due(10.05) and steps.due(None)
    assert Lockstep([1], 1.0, 1.0).due(0.0)  # uncapped by default
    assert Lockstep([1], 1.0, 1.0, min_period_s=-1.0).min_period_s == 0.0
