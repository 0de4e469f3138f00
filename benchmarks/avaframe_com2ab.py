"""Run AvaFrame's own com2AB on copies of the shipped cases (tests/hazard/avaframe_com2ab.json).

Needs AvaFrame in its own environment (pip avaframe==2.1 needs numpy < 2; not a dependency of runout):

    /path/to/avaframe-venv/bin/python benchmarks/avaframe_com2ab.py avaKot avaGar avaAlr avaParabola avaHelixChannel

It copies examples/avaframe/<case>/Inputs (DEM, LINES, POINTS, REL) to a temporary directory (com2AB
writes its Outputs/ there), runs com2AB.com2ABMain with AvaFrame's default configuration and prints
beta, alpha, alpha_j and AvaFrame's stations of the beta and runout points as JSON.
"""

import json
import pathlib
import shutil
import sys
import tempfile

from avaframe.com2AB import com2AB
from avaframe.in3Utils import cfgUtils

REPO = pathlib.Path(__file__).resolve().parents[1]


def station(s, i):
    return None if i is None else float(s[i])


def main(cases):
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            d = pathlib.Path(tmp) / case
            (d / "Inputs").mkdir(parents=True)
            for sub in ("LINES", "POINTS", "REL"):
                shutil.copytree(REPO / "examples" / "avaframe" / case / "Inputs" / sub, d / "Inputs" / sub)
            for dem in (REPO / "examples" / "avaframe" / case / "Inputs").glob("*.tif"):
                shutil.copy(dem, d / "Inputs" / dem.name)
            profiles = com2AB.com2ABMain(cfgUtils.getModuleConfig(com2AB), str(d))[-1]
            for name, p in profiles.items():
                s = p["s"]
                out[f"{case}:{name}"] = {
                    "beta": float(p["beta"]), "alpha": float(p["alpha"]),
                    "alphaSD": [float(v) for v in p["alphaSD"]], "s_beta": station(s, p["indBetaPoint"]),
                    "s_alpha": station(s, p["indAlpha"]), "s_alphaM1SD": station(s, p["indAlphaM1SD"]),
                    "s_alphaM2SD": station(s, p["indAlphaM2SD"]), "s_alphaP1SD": station(s, p["indAlphaP1SD"]),
                    "s_split": float(p["sSplit"])}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
