"""``ridgedyn mesh``: build the mesh, write a figure and a ParaView file, print its size and quality."""
from __future__ import annotations

from ridgedyn.apps.outputs import write_mesh_outputs
from ridgedyn.files import ensure_output_dir
from ridgedyn.cli.commands.common import add_config_args, config_from_args


def register(sub) -> None:
    p = sub.add_parser("mesh", help="build and inspect the ridged-skin mesh")
    add_config_args(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ridgedyn.fem.model import build_model

    cfg = config_from_args(args)
    out = ensure_output_dir(args.output)
    q = write_mesh_outputs(build_model(cfg), cfg, out)
    print(f"dofs: {q['dofs']} (free {q['free_dofs']}), vertices: {q['vertices']}, elements: {q['elements']}")
    print(f"edge length: {q['h_min']*1e6:.2f} .. {q['h_max']*1e6:.2f} um, minimum angle: {q['min_angle_deg']:.1f} deg")
    print(f"wrote {out/'mesh.png'}, {out/'mesh.vtu'}, {out/'mesh.json'}")
    return 0
