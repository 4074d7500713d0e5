"""Reading and writing surfaces.

Each supported file format is read into plain ``V`` (n, 3) and ``F`` (m, 3) arrays, its
sizes and counts checked against the file before anything is allocated; binary STL is
also written.
"""
