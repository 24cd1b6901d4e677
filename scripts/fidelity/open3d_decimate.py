#!/usr/bin/python3
"""open3d_decimate.py IN.ply OUT.ply FACES: Open3D's quadric decimation (simplify_quadric_decimation,
vertex colors carried) of a mesh, for the side-by-side fidelity runs (scripts/fidelity.sh)."""
import json, sys
import open3d as o3d

mesh = o3d.io.read_triangle_mesh(sys.argv[1])
out = mesh.simplify_quadric_decimation(int(sys.argv[3]))
out.remove_unreferenced_vertices()
o3d.io.write_triangle_mesh(sys.argv[2], out, write_ascii=False)
print(json.dumps({"output_faces": len(out.triangles)}))
