"""``bimnav demo``: the demo building's summary, and the server's options checked before it starts."""

from __future__ import annotations

import json

from conftest import bimnav_cli as bimnav


def test_demo_prints_the_demo_building():
    out = bimnav("demo", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert len(report["spaces"]) == 12 and len(report["doors"]) == 15


def test_demo_refuses_half_a_tls_pair_or_a_missing_certificate_before_serving(tmp_path):
    half = bimnav("demo", "--tls-cert", tmp_path / "cert.pem")
    assert half.returncode == 2 and "TLS needs both --tls-cert and --tls-key" in half.stderr
    missing = bimnav("demo", "--tls-cert", tmp_path / "cert.pem", "--tls-key", tmp_path / "key.pem")
    assert missing.returncode == 2 and "no such file (TLS certificate or key)" in missing.stderr
    assert "Traceback" not in half.stderr + missing.stderr


def test_demo_with_the_upper_floor_has_its_second_storey():
    ground = json.loads(bimnav("demo", "--json").stdout)
    upper = json.loads(bimnav("demo", "--json", "--upper-floor").stdout)
    assert len(ground["storeys"]) == 1 and len(upper["storeys"]) == 2
    assert {"PALIER R+1", "BUREAU 301"} <= {s["long_name"] for s in upper["spaces"]} - {
        s["long_name"] for s in ground["spaces"]}
