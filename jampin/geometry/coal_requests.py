"""``pin.GeometryData`` whose coal queries do not depend on the queries before them.

Pinocchio makes every distance and collision request with coal's cached GJK
guess: each query starts from where the previous one on that pair ended. The
answers then depend on the order of evaluation — the same configuration,
evaluated twice with another one in between, reported a penetration of
−1.21547e-06 m and then −9.85521e-07 m (coal's GJK tolerance is 1e-6 m), and a
collision test at a distance near its tolerance flipped between calls. jampin's
verdicts, refusals and touching reports must be functions of the configuration
alone, so every request here starts GJK from coal's default guess.
"""

from __future__ import annotations

import warnings

import coal
import pinocchio as pin


def geometry_data(geometry: pin.GeometryModel) -> pin.GeometryData:
    """A new ``GeometryData`` of ``geometry`` with history-free (default-guess) coal requests."""
    data = pin.GeometryData(geometry)
    with warnings.catch_warnings():  # the cached-guess flag is deprecated, but still read by coal
        warnings.simplefilter("ignore", DeprecationWarning)
        for request in (*data.distanceRequests, *data.collisionRequests):
            request.enable_cached_gjk_guess = False
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    return data
