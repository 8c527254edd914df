"""Convex powered-descent guidance (issue 12): lossless convexification + SCvx with drag.

:class:`DescentSpec` holds the vehicle and constraint data, :class:`DescentSOCP` the
parametrised convex subproblem (built once), :func:`plan_descent` the successive
convexification for one time of flight and :func:`plan_free_time` the search on it.
"""

from rlvstab.guidance.convex.problem import DescentSOCP, DescentSpec
from rlvstab.guidance.convex.scvx import (DescentPlan, dynamics_defect, initial_guess, linearise,
                                          plan_descent, plan_free_time)

__all__ = ["DescentSpec", "DescentSOCP", "DescentPlan", "plan_descent", "plan_free_time",
           "linearise", "dynamics_defect", "initial_guess"]
