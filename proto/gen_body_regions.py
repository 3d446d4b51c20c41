"""Generate build/gen/body_regions.h from proto/body_regions.json (never edit the output).

The ISO/TS 15066 body regions for the plant (sim/) and the controller (host/): names (index 0
"none", then the regions in file order, as the scenario key takes them), limits, effective
mass and spring constant in SI units.

usage: gen_body_regions.py BODY_REGIONS_JSON OUT_H
"""
import json
import pathlib
import sys

import bodyregions  # beside this script (and installed with the tools, pyproject.toml)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    try:
        t = bodyregions.load(argv[1])
    except bodyregions.BodyRegionError as exc:
        print(f"gen_body_regions: {exc}", file=sys.stderr)
        return 1
    out = [
        "/* Generated from proto/body_regions.json by proto/gen_body_regions.py. Do not edit. */",
        "#ifndef BODY_REGIONS_H", "#define BODY_REGIONS_H", "", "#include <stddef.h>", "",
        f"/* {t.source} */",
        f"#define BODY_REGION_COUNT {len(t.regions)}u",
        f"#define BODY_REGION_TRANSIENT_FACTOR {t.transient_factor!r}",
        "",
        "typedef struct {",
        "    const char *name;        /* scenario key value */",
        "    const char *description; /* the TS's wording */",
        "    double f_quasi_static_n; /* Table A.2 */",
        "    double f_transient_n;    /* BODY_REGION_TRANSIENT_FACTOR x quasi-static (A.3.2) */",
        "    double m_h_kg;           /* Table A.3: effective mass */",
        "    double k_n_m;            /* Table A.3: effective spring constant, N/m */",
        "} body_region;",
        "",
        "static const body_region BODY_REGIONS[BODY_REGION_COUNT] = {",
    ]
    for r in t.regions:
        out.append(f"    {{{json.dumps(r.name)}, {json.dumps(r.description)}, "
                   f"{r.quasi_static_force_n!r}, {t.transient_factor * r.quasi_static_force_n!r}, "
                   f"{r.effective_mass_kg!r}, {r.spring_constant_n_per_mm * 1e3!r}}},")
    out += ["};", "",
            "/* Index 0 \"none\", region i at i + 1; NULL-terminated (ini_keys' IK_ENUM). */",
            "static const char *const BODY_REGION_NAMES[BODY_REGION_COUNT + 2u] = {",
            "    \"none\", " + ", ".join(json.dumps(r.name) for r in t.regions) + ", NULL};",
            "", "#endif", ""]
    path = pathlib.Path(argv[2])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
