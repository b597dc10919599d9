"""Post-process a path of an :class:`~kns_ompl.ompl_adapter.OmplProblem`, whatever its state space."""

from __future__ import annotations

import numpy as np

__all__ = ["apply_to_problem"]


def apply_to_problem(problem, name: str, path, checker=None, **params) -> np.ndarray:
    """Post-processor ``name`` on ``path``, an (N, d) array of ``problem``'s states; returns (M, d).

    R^2 problems take the array route (:func:`kns_ompl.postprocess.apply`);
    rigid-body problems (SE2, SE3, R3: rows as in OMPL.app's path files) go
    through the problem's states (:func:`kns_ompl.postprocess.process_path`),
    so checks are the problem's ``si.checkMotion`` and orientations are kept.
    """
    from . import PathChecker, apply, process_path

    checker = checker or PathChecker.from_problem(problem)
    if problem.space_name == "R2":
        return apply(name, path, checker, **params)
    return problem.path_array(process_path(problem.array_path(path), name, checker, **params))
