#!/usr/bin/python3
"""Writes the Prestwood case family cases/prestwood/*.toml from prestwood-default.toml.

Only the backfill model, zone size and backfill joints differ between the variants: geometry,
masonry, loading and histories are the same in every file (cases/prestwood/README.md).
Run from the repository root: scripts/make_prestwood_cases.py
"""
import pathlib
import re

HERE = pathlib.Path(__file__).resolve().parent.parent / "cases" / "prestwood"
BASE = (HERE / "prestwood-default.toml").read_text()

ELASTIC_CELLS = """[materials.backfill_elastic] # paper 4.2.2: elastic cells, plasticity in the cell joints
law = "elastic"
density = "2000 kg/m3"
young = "0.3 GPa"
poisson = 0.3

"""


def variant(name, title, zone_size, voronoi=None, elastic=False, kn=None, ks=None):
    t = BASE
    t = re.sub(r"^# Prestwood Bridge.*?\n(?=name =)", title, t, flags=re.S)
    t = t.replace('name = "prestwood-default"', f'name = "{name}"')
    t = t.replace('zone_size = "0.20 m"', f'zone_size = "{zone_size}"')
    if voronoi is not None:
        material = "backfill_elastic" if elastic else "backfill_mc"
        t = t.replace('model = "block"\nmaterial = "backfill_mc"', f'model = "voronoi"\nmaterial = "{material}"')
        t = t.replace('extent = "0.725 m"       # model ends 0.725 m behind each intrados springing: 8.0 m long\n',
                      'extent = "0.725 m"       # model ends 0.725 m behind each intrados springing: 8.0 m long\n\n'
                      '[backfill.voronoi]\n'
                      f'cell_size = "{voronoi}"\n'
                      'seed = 1\n'
                      'lloyd_iterations = 0\n'
                      'min_edge_fraction = 0.2  # edges shorter than 0.2 v_i are merged away\n')
        if elastic:
            t = t.replace("[materials.platen]", ELASTIC_CELLS + "[materials.platen]")
        src = "paper Table 3, elastic cells" if elastic else "paper Table 3, elasto-plastic cells"
        t = t.replace("[mesh]",
                      f"[joints.backfill_backfill] # {src}: kn = Kn / v_i\n"
                      f'kn_times_cell_size = "{kn}"\n'
                      f'ks_times_cell_size = "{ks}"\n'
                      'friction = "37 deg"\n'
                      'cohesion = "7 kPa"\n'
                      'tension = "7 kPa"\n'
                      'dilation = "0 deg"\n\n[mesh]')
    (HERE / f"{name}.toml").write_text(t)


variant("prestwood-mc-block",
        "# Prestwood Bridge, backfill as one elasto-plastic (Mohr-Coulomb) block (paper 4.1), zones 0.1 m.\n"
        "# Geometry choices: README.md.\n", "0.10 m")
variant("prestwood-ep-voronoi-10cm",
        "# Prestwood Bridge, backfill as elasto-plastic Voronoi cells of 10 cm (paper 4.2.1), zones 0.1 m.\n"
        "# Geometry choices: README.md.\n", "0.10 m", voronoi="0.10 m", kn="200 MPa", ks="100 MPa")
for cm in (5, 10, 20, 30, 50, 75):
    variant(f"prestwood-el-voronoi-{cm}cm",
            f"# Prestwood Bridge, backfill as elastic Voronoi cells of {cm} cm (paper 4.2.2, Fig 17), zones 0.1 m.\n"
            "# Geometry choices: README.md.\n", "0.10 m", voronoi=f"{cm / 100:.2f} m", elastic=True,
            kn="20 MPa", ks="10 MPa")
# Figure 16: elastic 10 cm cells with other cell-joint stiffnesses (ks = kn / 2 as in Table 3).
for kn in (10, 50, 200):
    variant(f"prestwood-el-voronoi-10cm-kn{kn}",
            f"# Prestwood Bridge, elastic Voronoi cells of 10 cm with cell-joint kn = {kn} MPa / v_i\n"
            "# (paper Fig 16 stiffness study; the calibrated value is 20 MPa / v_i). Geometry choices: README.md.\n",
            "0.10 m", voronoi="0.10 m", elastic=True, kn=f"{kn} MPa", ks=f"{kn / 2:g} MPa")
