"""The mesh stage: surfaces as plain ``V``, ``F`` arrays, read, measured, judged and repaired.

Its parts, in the order data flows: the array basics (``arrays``, ``topology``,
``measures``, ``sampling``), reading and writing (``io``), the self-intersection detector
(``intersect``), the integrity measures built on it (``integrity``), and the verdict, the
repairs and the preparation of one clean body (``repair``).
"""
