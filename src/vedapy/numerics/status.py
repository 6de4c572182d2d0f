"""Status codes returned by the compiled kernels, and the exceptions they become."""
from __future__ import annotations

OK = 0
MAX_STEPS = 1
NON_FINITE = 2
STEP_TOO_SMALL = 3
CHATTER = 4
PAUSED = 5      # not a failure: the call took its step budget; call again to go on
EVENT_STOP = 6  # not a failure: an event asked for the caller (on_event's ACT_STOP); call again
# codes >= 10 come from the physical system (see engine.system)
TIP_THROUGH_SAMPLE = 10
CONTROLLER_NOT_SETTLED = 11
CANCELLED = 20

MESSAGES = {
    MAX_STEPS: ("the integrator exceeded its step budget; the problem may be much stiffer "
                "than expected (very stiff sample, tiny Q) - increase simulation.max_steps "
                "or check the parameters"),
    NON_FINITE: ("the state became non-finite (NaN or infinity); check the force model "
                 "parameters (e.g. a zero intermolecular distance) and the drive"),
    STEP_TOO_SMALL: ("the step size fell below 1e-14 of a period (a drive cycle, or a contact scan's output "
                     "window); the force is probably "
                     "discontinuous in a way the model does not declare, or far too stiff"),
    CHATTER: ("more than 50 consecutive zero-length events: the tip is chattering on a "
              "switching boundary; check the force model's switching functions"),
    TIP_THROUGH_SAMPLE: ("the tip passed through the sample (indentation beyond 10 times the "
                         "larger of tip radius and free amplitude (contact mode: the tip radius): the sample's repulsion cannot "
                         "stop the tip, or beyond a relaxing sample's element mesh, "
                         "sample.viscoelastic.max_indentation); use a stiffer sample, raise "
                         "max_indentation or check the model parameters (a relaxing sample "
                         "with sample.viscoelastic.history = 'continuous' keeps every dent: "
                         "a Maxwell fluid has no restoring force, so repeated taps dig "
                         "deeper; 'per-contact', VEDA's, starts each tap from an undeformed "
                         "surface)"),
    CONTROLLER_NOT_SETTLED: "the Z controller did not settle",
    CANCELLED: "cancelled by the user",
}


class SimulationError(RuntimeError):
    """A simulation that cannot proceed; the message says why and what to change."""

    def __init__(self, code: int, detail: str = ""):
        self.code = code
        msg = MESSAGES.get(code, f"integration failed with status {code}")
        super().__init__(f"{msg}{' (' + detail + ')' if detail else ''}")


def check(code: int, detail: str = "") -> None:
    """Raise SimulationError for a non-OK status."""
    if code != OK:
        raise SimulationError(int(code), detail)
