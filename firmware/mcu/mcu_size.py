#!/usr/bin/env python3
"""Flash and RAM use of the cuff node images against the per-node budget; no float in fixed.

usage: firmware/mcu/mcu_size.py [--flash-kib N] [--ram-kib N] ELF[:nofloat] ...

Flash = every allocated section stored in flash (vectors, code, constants, the .data
initialisers); RAM = .data + .bss + the reserved stack. Sizes come from binutils'
`arm-none-eabi-size -A`. An ELF marked :nofloat must not define or reference any
floating-point support routine (run-time ABI __aeabi_f*/__aeabi_d*, conversions *2f / *2d,
libgcc __*sf*/__*df*): `arm-none-eabi-nm` lists them. Exit 1 if a budget is exceeded or a
float routine is linked, 2 for bad arguments or an unreadable ELF.
"""
import argparse
import re
import subprocess
import sys

FLASH_SECTIONS = {".isr_vector", ".text", ".ARM.extab", ".ARM.exidx", ".data"}
RAM_SECTIONS = {".data", ".bss", ".stack"}
FLOAT_RE = re.compile(r"^(__aeabi_(c?[fd]\w*|\w*2[fd]\w*)|__\w*[sd]f\d?|__(float|fix)\w+)$")


def sections(elf):
    out = subprocess.run(["arm-none-eabi-size", "-A", elf], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"mcu_size: cannot read {elf}: {out.stderr.strip()}")
    sizes = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def float_symbols(elf):
    out = subprocess.run(["arm-none-eabi-nm", elf], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"mcu_size: cannot read symbols of {elf}: {out.stderr.strip()}")
    return sorted({line.split()[-1] for line in out.stdout.splitlines()
                   if line.split() and FLOAT_RE.match(line.split()[-1])})


def main(argv=None):
    p = argparse.ArgumentParser(prog="mcu_size")
    p.add_argument("--flash-kib", type=int, default=32)
    p.add_argument("--ram-kib", type=int, default=8)
    p.add_argument("elfs", nargs="+", metavar="ELF[:nofloat]")
    a = p.parse_args(argv)
    ok = True
    try:
        for spec in a.elfs:
            elf, _, flag = spec.partition(":")
            if flag not in ("", "nofloat"):
                p.error(f"unknown marker ':{flag}' on {elf} (want :nofloat)")
            s = sections(elf)
            flash = sum(v for k, v in s.items() if k in FLASH_SECTIONS)
            ram = sum(v for k, v in s.items() if k in RAM_SECTIONS)
            fl_ok = flash <= a.flash_kib * 1024
            ram_ok = ram <= a.ram_kib * 1024
            print(f"{elf}: flash {flash} B ({100.0 * flash / (a.flash_kib * 1024):.1f} % of "
                  f"{a.flash_kib} KiB){'' if fl_ok else '  OVER BUDGET'}, RAM {ram} B "
                  f"(data {s.get('.data', 0)} + bss {s.get('.bss', 0)} + stack "
                  f"{s.get('.stack', 0)}; {100.0 * ram / (a.ram_kib * 1024):.1f} % of "
                  f"{a.ram_kib} KiB){'' if ram_ok else '  OVER BUDGET'}")
            ok &= fl_ok and ram_ok
            if flag == "nofloat":
                syms = float_symbols(elf)
                if syms:
                    print(f"{elf}: FLOAT ROUTINES LINKED: {' '.join(syms)}")
                    ok = False
                else:
                    print(f"{elf}: no floating-point routine linked")
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
