"""`assist eval` argument errors exit 2 naming the key, before any cluster starts."""
import pytest

from assist_bringup.cli import main


@pytest.mark.parametrize('argv, named', [
    (['eval', 'feeding', '--trials', '5', '--vary', 'human.nose.radius=0:1'], 'human.nose'),
    (['eval', 'feeding', '--trials', '5', '--set', 'planner.gamma_mid=0.1'], 'planner.gamma_mid'),
    (['eval', 'dressing', '--trials', '5', '--vary', 'arm.shoulder_rate=0:x:y'], 'arm.shoulder_rate'),
    (['eval', 'glass', '--trials', '5', '--vary', 'reference.x_final_m=0:9'], 'reference.x_final_m'),
    (['eval', 'transport', '--trials', '5', '--vary', 'hand.noise_std_m'], 'hand.noise_std_m'),
    (['eval', 'feeding', '--trials', '5', '--vary', 'hands.frequency=0:2'], 'frequency'),
    (['eval', 'feeding', '--trials', '5', '--set', 'hands.count=1'], 'hands.count'),
    (['eval', 'cooking', '--trials', '5'], 'feeding'),
    (['eval', 'feeding', '--trials', '0'], '--trials'),
    (['eval', 'feeding', '--trials', '5', '--workers', '0'], '--workers'),
    (['eval', 'feeding', '--trials', '5', '--distribution', '/nonexistent.yaml'], 'not found'),
])
def test_bad_arguments_exit_2_naming_the_key(argv, named, capsys):
    assert main(argv) == 2
    assert named in capsys.readouterr().err


def test_trials_is_required():
    assert main(['eval', 'feeding']) == 2
