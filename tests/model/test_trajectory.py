"""The desired object motion X_d(t) (Zhao et al. sec. 4 by default): values, exact derivatives, timing, parameters."""
import math

import numpy as np
import pytest

from components.control.trajectory import OUTPUTS, START_TIME, CosineTrajectory, ObjectTrajectoryModel, cosine_motion
from components.errors import ConfigurationError
from components.interfaces import trajectory_parameters


def defaults(**changes):
    p = {port.name: port.start for port in trajectory_parameters()}
    p.update(changes)
    return p


@pytest.mark.parametrize("t", [0.0, 0.3, 1.0, 2.5, 7.77])
def test_default_is_the_papers_trajectory(t):
    x, v, a = CosineTrajectory.from_signals(defaults()).at(t)
    c, s = math.cos(2 * t), math.sin(2 * t)
    assert x == pytest.approx([1.5 + 0.2 * c, 1.0 + 0.2 * c, 0.05 * c], abs=1e-15)
    assert v == pytest.approx([-0.4 * s, -0.4 * s, -0.1 * s], abs=1e-15)
    assert a == pytest.approx([-0.8 * c, -0.8 * c, -0.2 * c], abs=1e-15)


@pytest.mark.parametrize("t", [0.1, 1.3, 4.0])
def test_derivatives_against_central_differences(t):
    """Central differences at h = 1e-4: truncation a w^3 h^2 / 6 = 1.4e-8 (a = 0.2, w = 3.5) for the rate and
    a w^4 h^2 / 12 = 2.5e-8 for the second difference, round-off 1e-16 / h and 1e-16 / h^2 = 1e-8;
    tolerances 5e-8 and 1e-6."""
    p = defaults(**{"x.frequency": 3.5, "y.phase": 0.4, "theta.amplitude": 0.3, "theta.centre": -0.2})
    trajectory, h = CosineTrajectory.from_signals(p), 1e-4
    (xm, _, _), (x0, v0, a0), (xp, _, _) = trajectory.at(t - h), trajectory.at(t), trajectory.at(t + h)
    assert (xp - xm) / (2 * h) == pytest.approx(v0, abs=5e-8)
    assert (xp - 2 * x0 + xm) / h ** 2 == pytest.approx(a0, abs=1e-6)


def test_each_axis_has_its_own_parameters():
    p = defaults(**{"x.centre": 0.1, "x.amplitude": 0.0, "y.frequency": 0.0, "theta.phase": math.pi / 2})
    x, v, a = CosineTrajectory.from_signals(p).at(0.7)
    assert x[0] == 0.1 and v[0] == 0.0 and a[0] == 0.0
    assert x[1] == pytest.approx(1.2) and v[1] == 0.0
    assert x[2] == pytest.approx(0.05 * math.cos(1.4 + math.pi / 2))


def test_outputs_are_the_values_at_the_blocks_current_time():
    block = ObjectTrajectoryModel.from_parameters(defaults())
    assert block.outputs()["xd.x"] == pytest.approx(1.7)
    out = block.step({}, 0.0, 0.01)
    assert out == block.outputs()
    expected = np.concatenate(cosine_motion(np.array([1.5, 1.0, 0.0]), np.array([0.2, 0.2, 0.05]), np.full(3, 2.0),
                                            np.zeros(3), 0.01))
    assert [out[n] for n in OUTPUTS] == pytest.approx(expected, abs=1e-15)
    block.set_state({"t": 3.0})
    assert block.outputs()["xd.theta"] == pytest.approx(0.05 * math.cos(6.0))


def test_starts_at_the_start_time():
    block = ObjectTrajectoryModel.from_parameters(defaults() | {START_TIME: 0.5})
    assert block.outputs()["xd.y"] == pytest.approx(1.0 + 0.2 * math.cos(1.0))


@pytest.mark.parametrize("name, value, message", [
    ("x.frequency", -2.0, "x.frequency must be >= 0, got -2.0"),
    ("theta.amplitude", float("nan"), "theta.amplitude must be finite"),
    ("y.centre", float("inf"), "y.centre must be finite"),
])
def test_bad_parameter_is_refused_by_name(name, value, message):
    with pytest.raises(ConfigurationError, match=message.replace(".", r"\.")):
        ObjectTrajectoryModel.from_parameters(defaults(**{name: value}))
