"""A prepared body: the prone mesh in the body frame with its landmarks.

This is the one small object of the pipeline that holds shared state: every
deformation reads the same prone vertices, faces and landmarks from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from undulate.body.frame import BodyFrame
from undulate.errors import ConfigError
from undulate.vocabulary import BEND_AXIS, BEND_PLANE_AXIS


@dataclass(frozen=True)
class Body:
    """A closed prone surface in the body frame (metres) and what the methods need of it.

    Attributes
    ----------
    kind : {"fish", "human"}
        Body family; decides the bending plane (fish ``x–y``, human ``x–z``).
    V : ndarray, shape (n, 3)
        Prone vertices in the body frame, metres, deduplicated.
    F : ndarray of int, shape (m, 3)
        Faces, outward, in the input file's triangle order.
    frame : BodyFrame
        Map from the input file's coordinates into the body frame; frames are
        written back through its inverse.
    landmarks : dict of str to ndarray
        Named points in the body frame (fish: ``nose``, ``tail``, ``fix_point``;
        human: ``fingertips``, ``shoulder``, ``T7``, ``L3``, ``hip``, ``knee``,
        ``ankle``, ``toe`` on the mid-plane, and others as read).
    name : str
        Short name used in reports.
    source : Path or None
        The mesh file the body was read from (None for a generated body).
    vertex_parts : ndarray of int, shape (n,), optional
        Body-part label per vertex (human), see :mod:`undulate.body.swimmer`.
    notes : tuple of str
        What was changed on loading (``--repair``), for the run's report.
    bend : {"lateral", "dorsoventral"} or None
        Bend plane of a fish (METHODS §2.4); None bends by kind (fish lateral,
        human swimmers dorsoventral).
    input_vertices : ndarray of int, shape (n,), optional
        When the vertices were renumbered after reading
        (:func:`undulate.body.layout.laid_out`): vertex ``i`` is the input's
        (deduplicated) vertex ``input_vertices[i]``; None when the numbering is the
        input's.
    landmark_report : dict
        Human: where the landmarks came from (``source``: the file, or ``"auto"``),
        the landmarks table found automatically (``table``, the JSON a run writes as
        ``landmarks.json``, in the input's coordinates) and the pose check's figures
        (``arm_angle_deg``, ``leg_spread_deg``); empty for a fish.
    length_from : str
        Where the body's length came from (``body.length``, ``mesh.unit``, the record of a
        prepared file, or metres assumed), for the run's report; empty when not stated.
    """

    kind: str
    V: np.ndarray
    F: np.ndarray
    frame: BodyFrame = field(default_factory=lambda: BodyFrame(R=np.eye(3)))
    landmarks: dict = field(default_factory=dict)
    name: str = "body"
    source: Path | None = None
    vertex_parts: np.ndarray | None = None
    notes: tuple = ()
    input_vertices: np.ndarray | None = None
    landmark_report: dict = field(default_factory=dict)
    bend: str | None = None
    length_from: str = ""

    def __post_init__(self):
        if self.bend is not None and self.bend not in BEND_PLANE_AXIS:
            raise ConfigError(
                f"body.bend = {self.bend!r}: choose {' or '.join(map(repr, BEND_PLANE_AXIS))}"
            )

    @property
    def bend_axis(self) -> int:
        """Index of the bending-plane coordinate ``w``: 1 (``y``) or 2 (``z``).

        ``body.bend`` when given (METHODS §2.4), else by kind: fish bend laterally,
        human swimmers dorsoventrally.
        """
        return BEND_PLANE_AXIS[self.bend] if self.bend is not None else BEND_AXIS[self.kind]

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.V.shape[0])

    @property
    def n_faces(self) -> int:
        """Number of faces."""
        return int(self.F.shape[0])
