"""The sensors a trial reads at every physics step: joint positions, the tip, contacts.

A trial simulates whole stretches of control periods in one :func:`mujoco.rollout.rollout`
call (:mod:`sim.pipeline.stretch`); MuJoCo then reports, per physics step, what the harness
used to read from ``MjData`` in Python after each step:

- ``framepos`` of every link body and of the ``tip`` site: the chain's joint positions;
- one ``contact`` sensor matching every contact (``data="found"``): how many contacts MuJoCo's
  collision found, so that the steps with contacts (the rare ones) are known.

A sensor is computed inside ``mj_step`` before the state is integrated, so the values recorded
for step ``j`` describe the state before step ``j`` (after step ``j - 1``), as ``MjData.contact``
after ``mj_step`` does. One sensor per geom pair would name the pairs directly, but costs 20 %
of a physics step on the paper's arm (31 pairs); one for all costs 2 %, and the few steps with
contacts are classified from MuJoCo's contact list at their pose instead.
:func:`add_trial_sensors` adds the sensors to a scene's spec
(``build_scene(..., extend=add_trial_sensors)``); :class:`TrialSensors` finds them.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .index import SceneIndex

__all__ = ["CONTACTS", "POSITION_PREFIX", "TrialSensors", "add_trial_sensors"]

POSITION_PREFIX = "trial_pos:"
"""Name prefix of the joint-position sensors (``trial_pos:link1`` .. ``trial_pos:tip``)."""
CONTACTS = "trial_contacts"
"""Name of the sensor counting MuJoCo's contacts."""

_FOUND = 1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)


def add_trial_sensors(spec: mujoco.MjSpec) -> None:
    """Add the trial sensors to a scene's spec (names per :mod:`sim.pipeline.index`).

    Links are the bodies ``link1..linkN``, chained in order, ending in the site ``tip``.
    """
    bodies = {body.name for body in spec.bodies}
    k = 1
    while f"link{k}" in bodies:
        _position(spec, mujoco.mjtObj.mjOBJ_XBODY, f"link{k}")
        k += 1
    _position(spec, mujoco.mjtObj.mjOBJ_SITE, "tip")
    sensor = spec.add_sensor()
    sensor.name = CONTACTS
    sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
    sensor.intprm[0] = _FOUND  # no matching criterion: every contact
    sensor.intprm[1] = 0
    sensor.intprm[2] = 1


def _position(spec: mujoco.MjSpec, objtype: mujoco.mjtObj, name: str) -> None:
    sensor = spec.add_sensor()
    sensor.name = f"{POSITION_PREFIX}{name}"
    sensor.type = mujoco.mjtSensor.mjSENS_FRAMEPOS
    sensor.objtype = objtype
    sensor.objname = name


class TrialSensors:
    """Where the trial sensors are in ``sensordata``.

    Args:
        model: A scene compiled with :func:`add_trial_sensors`.
        index: Its :class:`SceneIndex`.

    Attributes:
        chain_columns: Columns (n+1, 2) of the joint positions' paper-plane coordinates (world
            x and z), base first, the tip last.
        contacts_column: Column of the number of contacts in MuJoCo's contact list.

    Raises:
        ValueError: The model lacks one of the sensors.
    """

    def __init__(self, model: mujoco.MjModel, index: SceneIndex) -> None:
        names = {model.sensor(i).name: i for i in range(model.nsensor)}
        wanted = [POSITION_PREFIX + f"link{k + 1}" for k in range(index.n_links)]
        wanted += [POSITION_PREFIX + "tip", CONTACTS]
        missing = [name for name in wanted if name not in names]
        if missing:
            raise ValueError(
                f"scene model: no trial sensors {missing}; build the scene with "
                "build_scene(..., extend=sim.pipeline.sensors.add_trial_sensors)"
            )
        adr = model.sensor_adr
        starts = np.array([adr[names[name]] for name in wanted[:-1]])
        self.chain_columns = np.column_stack([starts, starts + 2])
        self.contacts_column = int(adr[names[CONTACTS]])
