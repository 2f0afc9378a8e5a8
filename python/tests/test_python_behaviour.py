"""Behaviours written in Python (nspfem.PythonBehaviour over nspfem_behaviour_new_host)."""

import gc
import threading

import numpy as np
import pytest

import nspfem
import nspfem.host
from _common import NumpyElastic, bar_model, fields, requires_host

pytestmark = requires_host


def test_numpy_elastic_equals_builtin():
    a, _ = bar_model(nspfem.Behaviour.builtin("elastic"), nu=0.25)
    b, _ = bar_model(nspfem.Behaviour.from_python(NumpyElastic()), nu=0.25)
    a.advance_to(2.0)
    b.advance_to(2.0)
    assert a.steps == b.steps
    scale = np.abs(a.positions()).max()
    assert np.abs(a.positions() - b.positions()).max() <= 1e-12 * scale
    s = np.abs(a.stresses()).max()
    assert np.abs(a.stresses() - b.stresses()).max() <= 1e-12 * s


class Failing(NumpyElastic):
    """Elastic until ``fail`` is set, then raises."""

    name = "failing"

    def __init__(self):
        self.fail = False
        self.calls = 0

    def integrate(self, *args):
        self.calls += 1
        if self.fail:
            raise RuntimeError("boom: strain out of range")
        return super().integrate(*args)


def test_raising_behaviour_leaves_the_model_as_it_was():
    obj = Failing()
    m, _ = bar_model(nspfem.Behaviour.from_python(obj))
    m.advance_to(0.5)
    before = fields(m)
    obj.fail = True
    with pytest.raises(nspfem.IntegrationError) as info:
        m.step()
    assert "RuntimeError: boom: strain out of range" in str(info.value)
    assert isinstance(info.value.__cause__, RuntimeError)
    assert info.value.function == "nspfem_model_step"
    after = fields(m)
    assert after.keys() == before.keys()
    for k in before:
        assert after[k] == before[k], f"{k} changed by the failed step"
    # It goes on as if nothing happened: same as a run that never failed.
    obj.fail = False
    m.advance_to(1.0)
    ref, _ = bar_model(nspfem.Behaviour.from_python(NumpyElastic()))
    ref.advance_to(0.5)
    ref.advance_to(1.0)
    assert fields(ref) == fields(m)


class Retry(NumpyElastic):
    """Asks for a smaller step once, through IntegrationFailure."""

    name = "retry_once"

    def __init__(self):
        self.asked = False
        self.outcomes = []

    def integrate(self, dt, *args):
        if not self.asked:
            self.asked = True
            raise nspfem.IntegrationFailure("too large a step", point=3, rdt=0.5)
        return super().integrate(dt, *args)

    def commit(self):
        self.outcomes.append(1)

    def reject(self):
        self.outcomes.append(0)


def test_integration_failure_asks_for_a_retry():
    obj = Retry()
    m, _ = bar_model(nspfem.Behaviour.from_python(obj))
    m.prepare()
    dt0 = m.dt
    info = m.step()
    assert info.retries == 1
    assert info.dt == pytest.approx(0.5 * dt0, rel=1e-12)
    assert obj.outcomes == [0, 1]


@pytest.mark.parametrize(
    "result, text",
    [
        (lambda n: np.zeros((n, 3)), "stress1 of shape"),
        (lambda n: np.full((n, 4), np.nan), "non-finite stress1"),
        (lambda n: None, "returned None"),
        (lambda n: (np.zeros((n, 4)), np.zeros((n, 2))), "isv1 of shape"),
    ],
)
def test_bad_results_fail_cleanly(result, text):
    class Bad(NumpyElastic):
        name = "bad_result"

        def integrate(self, dt, nodes, *args):
            return result(len(nodes))

    m, _ = bar_model(nspfem.Behaviour.from_python(Bad()))
    before = fields(m)
    with pytest.raises(nspfem.IntegrationError, match=text):
        m.step()
    assert fields(m) == before


class Accumulating(NumpyElastic):
    """Elastic, with a scalar state: the accumulated |Δε_xx|."""

    name = "accumulating"
    internal_state_variables = ["AccumulatedStrain", "Calls"]

    def integrate(self, dt, nodes, strain0, dstrain, stress0, isv0, mp):
        isv1 = isv0.copy()
        isv1[:, 0] += np.abs(dstrain[:, 0])
        isv1[:, 1] += 1.0
        return super().integrate(dt, nodes, strain0, dstrain, stress0, isv0, mp), isv1


def test_internal_state_of_a_python_behaviour():
    b = nspfem.Behaviour.from_python(Accumulating())
    assert b.name == "accumulating"
    assert b.internal_state_variables == ["AccumulatedStrain", "Calls"]
    assert b.material_properties == ["YoungModulus", "PoissonRatio"]
    m, _ = bar_model(b)
    m.set_internal_state(0, "Calls", 10.0)
    for _ in range(5):
        m.step()
    assert np.all(m.internal_state("Calls") == 15.0)
    acc = m.internal_state("AccumulatedStrain")
    assert acc.shape == (306,) and acc.max() > 0
    with pytest.raises(nspfem.InvalidInput):
        m.save("/tmp/never-written.nspfem")


def test_wave_speed_given_by_the_class():
    class Slow(NumpyElastic):
        name = "slow"
        material_properties = ["YoungModulus", "PoissonRatio"]
        wave_speed = 5.0  # m/s instead of sqrt(E/rho) = 10

    a, _ = bar_model(nspfem.Behaviour.from_python(NumpyElastic()))
    b, _ = bar_model(nspfem.Behaviour.from_python(Slow()))
    a.prepare()
    b.prepare()
    assert b.dt == pytest.approx(2 * a.dt, rel=1e-12)


def test_bad_python_behaviour_definitions():
    class NoProps(nspfem.PythonBehaviour):
        name = "no_props"

    with pytest.raises(nspfem.InvalidInput, match="YoungModulus"):
        nspfem.Behaviour.from_python(NoProps())

    class Dup(NumpyElastic):
        internal_state_variables = ["A", "A"]

    with pytest.raises(nspfem.InvalidInput, match="more than once"):
        nspfem.Behaviour.from_python(Dup())

    with pytest.raises(nspfem.InvalidInput, match="instance"):
        nspfem.Behaviour.from_python(NumpyElastic)

    class Unnamed(NumpyElastic):
        name = ""

    with pytest.raises(nspfem.InvalidInput, match="name"):
        nspfem.Behaviour.from_python(Unnamed())


def test_the_registry_releases_the_object():
    gc.collect()
    n0 = len(nspfem.host._REGISTRY)
    b = nspfem.Behaviour.from_python(NumpyElastic())
    m, _ = bar_model(b)
    b.close()  # the model keeps its reference
    m.step()
    assert len(nspfem.host._REGISTRY) == n0 + 1
    m.close()
    assert len(nspfem.host._REGISTRY) == n0


def test_python_exception_in_advance_to_keeps_completed_steps():
    obj = Failing()
    m, _ = bar_model(nspfem.Behaviour.from_python(obj))
    seen = []

    def cb(t, dt, steps):
        seen.append(steps)
        if steps == 3:
            obj.fail = True

    m.set_step_callback(cb)
    with pytest.raises(nspfem.IntegrationError, match="boom"):
        m.advance_to(1.0)
    assert m.steps == 3 and seen == [1, 2, 3]


def test_step_with_python_behaviour_from_another_thread():
    m, _ = bar_model(nspfem.Behaviour.from_python(NumpyElastic()))
    errors = []

    def work():
        try:
            m.advance_to(0.5)
        except BaseException as e:  # pragma: no cover
            errors.append(e)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert not errors and m.time == pytest.approx(0.5)
