"""The E2E golden vectors used by tests/unit/e2e (e2e_vectors.h) are the autosar-e2e
package's output, regenerated here and compared byte for byte."""
import pathlib
import subprocess
import sys

from e2e.p11 import E2E_P11_DATAID_NIBBLE, e2e_p11_check, e2e_p11_protect

ROOT = pathlib.Path(__file__).resolve().parents[3]
GEN = ROOT / "tests" / "unit" / "e2e" / "gen_e2e_vectors.py"


def test_committed_vectors_match_package(tmp_path):
    out = tmp_path / "v.h"
    subprocess.run([sys.executable, str(GEN), str(out)], check=True)
    assert out.read_text() == (GEN.parent / "e2e_vectors.h").read_text()


def test_published_vectors_with_package():
    d = bytearray(8)
    e2e_p11_protect(d, 0x123, increment_counter=False)
    assert d[0] == 0xCC
    d = bytearray(8)
    e2e_p11_protect(d, 0x123, data_id_mode=E2E_P11_DATAID_NIBBLE, increment_counter=False)
    assert (d[1], d[0]) == (0x10, 0x2A)
    assert e2e_p11_check(d, 0x123, data_id_mode=E2E_P11_DATAID_NIBBLE)


def test_generator_usage_error():
    p = subprocess.run([sys.executable, str(GEN)], capture_output=True, text=True)
    assert p.returncode == 2 and "usage" in p.stderr
