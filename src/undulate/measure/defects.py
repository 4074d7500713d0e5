"""Where a frame folds or self-intersects, in words for the run's record (METHODS §1)."""

from __future__ import annotations

import numpy as np

from undulate.body.body import Body
from undulate.deform.pose import Deformation
from undulate.measure.fold_report import body_parts, side_name
from undulate.measure.metrics import FrameMetrics
from undulate.vocabulary import FISH_PARTS, JOINT_NAMES, PART_NAMES


def defect_location(body: Body, faces: np.ndarray, fins=None) -> str:
    """Say where on the body the faces ``faces`` lie, for reports.

    A fish gets the range of the faces' axial position as a fraction of the body
    length from the nose and, given its fins (:class:`~undulate.deform.fish.fins.Fins`),
    the side and the part (fin, head, body, tail, fluke); a human gets the face count
    near each joint (the pivot nearest along the body axis) and per body part.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if faces.size == 0:
        return ""
    x = body.V[body.F[faces], 0].mean(axis=1)
    if body.kind == "human" and all(j in body.landmarks for j in JOINT_NAMES):
        pivots = np.array([body.landmarks[j][0] for j in JOINT_NAMES])
        near = np.bincount(np.abs(x[:, None] - pivots).argmin(axis=1), minlength=len(pivots))
        text = ", ".join(f"{JOINT_NAMES[i]} {c}" for i, c in enumerate(near) if c)
        if body.vertex_parts is not None:
            counts = np.bincount(body.vertex_parts[body.F[faces, 0]], minlength=len(PART_NAMES))
            text += " (" + ", ".join(f"{PART_NAMES[i]} {c}" for i, c in enumerate(counts)
                                     if c) + ")"
        return "near " + text
    lo, hi = body.V[:, 0].min(), body.V[:, 0].max()
    a, b = (x.min() - lo) / (hi - lo), (x.max() - lo) / (hi - lo)
    text = f"x/L {a:.2f}-{b:.2f} from the nose"
    if body.kind == "fish" and fins is not None:
        text += ", " + _fish_side_part(body, faces, fins)
    return text


def _fish_side_part(body: Body, faces: np.ndarray, fins) -> str:
    """``"<side> side, on the <part>"`` of fish faces (METHODS §2.6)."""
    w = body.bend_axis
    c = body.V[body.F[faces]].mean(axis=1)
    signs = set(np.sign(c[:, w]).astype(int).tolist()) - {0}
    side = (side_name(w, signs.pop()) + " side") if len(signs) == 1 else "both sides"
    vi = body.F[faces].ravel()
    part = body_parts(body, body.V[vi, 0], fins.mask(len(body.V))[vi])[1].max()
    return f"{side}, on the {FISH_PARTS[int(part)]}"


def frame_defects(body: Body, deformation: Deformation, m: FrameMetrics) -> dict | None:
    """A report entry for a frame that folds or adds self-intersections, else None.

    Self-intersecting pairs the prone mesh already has are the input's own, not the
    method's, and are not reported here (``self_intersections_prone`` in the summary).

    Besides the mesh checks of :func:`~undulate.measure.metrics.measure_pose`, a method
    may offer a continuum check :meth:`~undulate.deform.pose.Deformation.fold_check`
    (the fish's ``κ w0 >= 1``, METHODS §2.2).
    """
    entry = {}
    fc = deformation.fold_check(m.t)
    if fc is not None:
        if fc.folded:
            L = body.landmarks["tail"][0] - body.landmarks["nose"][0]
            x_f = body.landmarks["fix_point"][0] - body.landmarks["nose"][0]
            a, b = ((x_f + x) / L for x in fc.X_range)
            entry["curvature_fold"] = (
                f"kappa*w0 >= 1 at {fc.n_vertices} vertices, x/L {a:.2f}-{b:.2f} from the "
                f"nose (max kappa*w0 = {fc.max_kw:.2f})"
            )
    if m.folds > 0:
        entry["folds"] = m.folds
        entry["folds_where"] = defect_location(body, m.fold_faces,
                                               getattr(deformation, "fins", None))
    if m.self_intersections_added > 0:
        entry["self_intersections_added"] = m.self_intersections_added
        entry["self_intersections_where"] = defect_location(
            body, m.added_faces, getattr(deformation, "fins", None))
    if not entry:
        return None
    return {"frame": m.frame, "t": m.t, **entry}
