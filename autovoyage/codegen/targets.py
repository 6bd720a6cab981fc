"""The one table of every symbolic function that is code-generated to C.

To add a function: write a pure builder in ``autovoyage/symbolic/`` that returns a named
``casadi.Function`` with dense inputs and outputs, add one line here (key = the Function's
name = its C symbol), run ``autovoyage codegen`` and commit ``generated/``. A closed-loop step
(:func:`~autovoyage.codegen.driver.is_loop_step`) gets its C loop to the event in the same file.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca

from autovoyage.symbolic import allocation, backstepping, closed_loop, csad, observer, pathgen, pid

__all__ = ["ROLLOUT_STEPS", "STRETCH_STEPS", "TARGETS"]

ROLLOUT_STEPS = 1000  # RK4 steps per call of the generated plant rollout
# closed-loop steps of a stretch that has no event to run to (a vessel holding looks again)
STRETCH_STEPS = 250

TARGETS: dict[str, Callable[[], ca.Function]] = {
    "csad_design_rhs": csad.design_model,
    "csad_thrust_force": csad.thrust_force,
    "csad_rhs": csad.maneuvering_rhs,
    "csad_rk4": csad.rk4_step,
    "csad_rollout": lambda: csad.rollout(steps=ROLLOUT_STEPS),
    "allocation_qp": allocation.allocation_qp,
    "allocation_azimuths": allocation.azimuth_command,
    "allocation_step": allocation.allocation_step,
    "path_segment": pathgen.segment,
    "path_point": pathgen.path_point,
    "path_heading": pathgen.heading,
    "path_speed": pathgen.speed,
    "path_speed_ratio": pathgen.speed_ratio,
    "path_reference": pathgen.reference,
    "guidance_s_dot": pathgen.guidance,
    "backstepping_tau": backstepping.backstepping_law,
    "pid_tau": pid.pid_law,
    "observer_rhs": observer.observer_rhs,
    "observer_step": observer.observer_step,
    # the voyage's closed-loop steps, each with its C loop to the event (codegen.driver)
    "voyage_step_backstepping": lambda: closed_loop.step(closed_loop.LoopOptions("backstepping")),
    "voyage_step_pid": lambda: closed_loop.step(closed_loop.LoopOptions("pid")),
}
