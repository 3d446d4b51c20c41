"""Generate C headers from proto/cuffs.json (never edit the output by hand).

OUT_DIR/cuff_desc.h: counts, node ids and links, integers only (the fixed-point firmware
includes it); OUT_DIR/cuff_geom.h: module poses in their link frames (host and plant).

usage: gen_cuff_desc.py CUFFS_JSON OUT_DIR
"""
import pathlib
import sys

import cuffdesc  # beside this script (and installed with the tools, pyproject.toml)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    try:
        cuffs = cuffdesc.load(argv[1])
    except cuffdesc.CuffDescError as exc:
        print(f"gen_cuff_desc: {exc}", file=sys.stderr)
        return 1
    total = sum(len(c.modules) for c in cuffs)
    mx = max(len(c.modules) for c in cuffs)
    head = "/* Generated from proto/cuffs.json by proto/gen_cuff_desc.py. Do not edit. */"
    desc = [
        head, "#ifndef CUFF_DESC_H", "#define CUFF_DESC_H", "#include <stdint.h>", "",
        f"#define CUFF_COUNT {len(cuffs)}u",
        f"#define CUFF_MODULES_MAX {mx}u      /* most modules on one cuff */",
        f"#define CUFF_MODULES_TOTAL {total}u",
        "",
        "typedef struct {",
        "    uint8_t cuff;          /* 1..CUFF_COUNT */",
        "    uint8_t node_id;       /* CAN node id */",
        "    uint8_t link;          /* 1..7: the link the cuff is mounted on */",
        "    uint8_t module_count;",
        "} cuff_desc;",
        "",
        "static const cuff_desc CUFF_DESC[CUFF_COUNT] = {",
    ]
    desc += [f"    {{{c.cuff}u, {c.node_id}u, {c.link}u, {len(c.modules)}u}}," for c in cuffs]
    desc += ["};", "", "#endif", ""]
    geom = [
        head, "#ifndef CUFF_GEOM_H", "#define CUFF_GEOM_H", '#include "cuff_desc.h"', "",
        "typedef struct {",
        "    double pos_m[3];   /* module position in its link frame */",
        "    double dir[3];     /* unit viewing direction in its link frame */",
        "} cuff_module_geom;",
        "",
        "typedef struct {",
        "    double radius_m;",
        "    cuff_module_geom modules[CUFF_MODULES_MAX];",
        "} cuff_geom;",
        "",
        "static const cuff_geom CUFF_GEOM[CUFF_COUNT] = {",
    ]
    for c in cuffs:
        mods = ",\n".join(
            "        {{%.17g, %.17g, %.17g}, {%.17g, %.17g, %.17g}}" % (*m.pos_m, *m.dir)
            for m in c.modules)
        geom.append(f"    {{{c.radius_m!r}, {{\n{mods}\n    }}}},")
    geom += ["};", "", "#endif", ""]
    out = pathlib.Path(argv[2])
    out.mkdir(parents=True, exist_ok=True)
    (out / "cuff_desc.h").write_text("\n".join(desc))
    (out / "cuff_geom.h").write_text("\n".join(geom))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
