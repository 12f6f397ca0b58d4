"""docs/extending.md's walk-through, run: a new sim.* switch and a new learner setting are each a
schema field (its default, allowed values and doc in one line) and a slot of the kernel's
parameter layout (the switch read by name from the vector's record, the learner setting by its
index); the one check and the packing need nothing else."""

from dataclasses import dataclass
from enum import IntEnum

import pytest
from numba import njit

from learners import _world_model as WM
from learners.cmac_model import CMACModelConf
from soccer import _kernels as K
from soccer.config import SimConf, sim_params
from soccer.schema import Layout, check, choice, flag, number, pack


@dataclass
class WindySim(SimConf):
    wind: float = number(0.0, 0, 1, doc="ours: the ball drifts east by this per step")  # place 1


WIND_PARAMS = Layout(K.PARAMS)
WIND_PARAMS.slot("wind")  # place 2 (place 3: the kernel reading p.wind)
wind_record = WIND_PARAMS.reader()


@njit
def wind_of(params):
    """A compiled kernel's read of the new switch: params float64 (N_PARAMS + 1,)."""
    p = wind_record(params)
    return p.wind


class Trace(IntEnum):  # (the kernel's module declares it)
    off = 0
    on = 1


@dataclass
class TracedModel(CMACModelConf):
    trace: str = choice("off", Trace, "ours: keep a trace")  # place 1
    eager: bool = flag(False, "ours: sweep eagerly")


TRACED_LP = Layout(WM.LP)
TRACED_LP.slot("trace")  # place 2 (place 3: the kernel reading named(lp).trace)
TRACED_LP.slot("eager")
traced_record = TRACED_LP.reader()


@njit
def traced_of(lp):
    """The kernel's reads of the two new settings by name."""
    p = traced_record(lp)
    return p.trace, p.eager, p.non_pessimistic


def test_a_new_sim_switch_is_a_field_and_a_slot():
    sim = check(WindySim, {"wind": 0.25}, "sim.")
    params = pack(WIND_PARAMS, sim)
    assert wind_of(params) == 0.25 and WIND_PARAMS.values(params).wind == 0.25
    assert params.size == K.N_PARAMS + 1
    assert params[:K.N_PARAMS].tolist() == sim_params({}).tolist()  # every other slot as before
    assert wind_of(pack(WIND_PARAMS, check(WindySim, {}))) == 0.0  # its default
    with pytest.raises(ValueError, match=r"^sim\.wind: 2 is not allowed \(allowed: a number in \[0, 1\]\)$"):
        check(WindySim, {"wind": 2}, "sim.")
    with pytest.raises(ValueError, match=r"^sim\.wind: 'strong' is not allowed \(allowed: a number in \[0, 1\]\)$"):
        check(WindySim, {"wind": "strong"}, "sim.")


@pytest.mark.parametrize("team_size", [1, 3])
def test_a_new_learner_setting_is_a_field_and_a_slot(team_size):
    cfg = TracedModel.typed({"name": "cmac_model", "trace": "on", "eager": True})
    lp = pack(TRACED_LP, cfg, team_size)
    trace, eager, non_pessimistic = traced_of(lp)
    assert (trace, eager) == (Trace.on.value, 1.0)  # a choice: its member's value; a flag: 0 / 1
    assert lp[:WM.N_LP].tolist() == pack(WM.LP, CMACModelConf(), team_size).tolist()
    assert non_pessimistic == float(team_size == 3)  # a per-team-size value: the team's
    with pytest.raises(ValueError, match=r"^learner\.trace: 'maybe' is not allowed \(allowed: off \| on\)$"):
        TracedModel.typed({"name": "cmac_model", "trace": "maybe"})
