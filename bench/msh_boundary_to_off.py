#!/usr/bin/env python3
"""msh_boundary_to_off.py IN.msh OUT.off: the boundary surface of a tetrahedral mesh in gmsh's
ASCII MSH 2.2 format (faces belonging to exactly one tet), as an OFF file for `tetgen -p`.
Vertices are renumbered to those the surface uses, in their order in the file. `make bench-huge`
runs it on the shared armadillo_tetgen310K.msh, whose boundary is the original scanned surface
(TetGen kept it with -Y)."""
import sys
from collections import Counter


def read_msh22(path):
    with open(path) as f:
        lines = iter(f.read().splitlines())
    points, tets = {}, []
    for line in lines:
        if line == "$MeshFormat":
            version = next(lines).split()
            if version[0] != "2.2" or version[1] != "0":
                sys.exit(f"{path}: MSH {version[0]} (file type {version[1]}); this script reads ASCII MSH 2.2")
        elif line == "$Nodes":
            for _ in range(int(next(lines))):
                k, x, y, z = next(lines).split()
                points[int(k)] = (x, y, z)
        elif line == "$Elements":
            for _ in range(int(next(lines))):
                fields = next(lines).split()
                if fields[1] == "4":  # 4-node tetrahedron
                    tags = int(fields[2])
                    tets.append(tuple(int(v) for v in fields[3 + tags:7 + tags]))
    if not tets:
        sys.exit(f"{path}: no tetrahedra")
    return points, tets


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    points, tets = read_msh22(sys.argv[1])
    faces = Counter()
    oriented = {}
    for a, b, c, d in tets:
        for face in ((b, c, d), (a, d, c), (a, b, d), (a, c, b)):
            key = tuple(sorted(face))
            faces[key] += 1
            oriented[key] = face
    boundary = [oriented[k] for k, count in faces.items() if count == 1]
    used = sorted({v for face in boundary for v in face})
    index = {v: i for i, v in enumerate(used)}
    with open(sys.argv[2], "w") as out:
        out.write(f"OFF\n{len(used)} {len(boundary)} 0\n")
        for v in used:
            out.write(" ".join(points[v]) + "\n")
        for face in boundary:
            out.write("3 " + " ".join(str(index[v]) for v in face) + "\n")
    print(f"{sys.argv[2]}: {len(used)} vertices, {len(boundary)} triangles from {len(tets)} tets")


if __name__ == "__main__":
    main()
