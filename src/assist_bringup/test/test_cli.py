"""The assist command's skeleton: scenario listing, argument errors, exit codes."""
import subprocess
import sys

import pytest

from assist_bringup.cli import main
from assist_common.params.registry import SCENARIOS


def test_scenarios_lists_all_28(capsys):
    assert main(['scenarios']) == 0
    out = capsys.readouterr().out
    names = [n for line in out.splitlines() for n in line.split(':', 1)[1].split()]
    assert names == [n for ns in SCENARIOS.values() for n in ns]
    assert len(names) == 28


def test_unknown_task_exits_2_with_valid_names(capsys):
    assert main(['sim', 'cooking', '--scenario', 'x']) == 2
    err = capsys.readouterr().err
    assert 'feeding' in err and 'glass' in err


def test_unknown_scenario_exits_2(capsys):
    assert main(['sim', 'dressing', '--scenario', 'static_30']) == 2
    assert 'static_45' in capsys.readouterr().err


def test_bad_set_exits_2_naming_key(capsys):
    assert main(['sim', 'glass', '--scenario', 'step', '--set', 'reference.x_final_m=abc']) == 2
    assert 'reference.x_final_m' in capsys.readouterr().err


def test_bad_arguments_exit_2():
    assert main(['sim']) == 2


def test_node_unknown_executable_exits_2(capsys):
    assert main(['node', 'human_sim', 'nope']) == 2
    assert 'human_sim' in capsys.readouterr().err


def test_assist_is_a_command_in_the_venv():
    from pathlib import Path
    exe = Path(sys.executable).parent / 'assist'
    out = subprocess.run([str(exe), 'scenarios'], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 'feeding:' in out.stdout


def test_sigint_interrupts_even_when_the_process_started_with_it_ignored():
    import signal
    from assist_bringup.cli import take_signals
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)     # what a background job inherits
        take_signals()
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGTERM)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
