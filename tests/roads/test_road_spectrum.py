"""road-spectrum: ISO 8608 roughness, waviness and class of CRG and CSV tracks."""

import json
import math
from pathlib import Path

import numpy as np
import pycrg
import pytest

from regen_suspension.cli import main
from regen_suspension.roads.profiles import ISO8608_CLASSES, SampledProfile, iso8608_profile
from regen_suspension.roads.spectrum import class_bounds, iso8608_class, track_spectrum

DATA = Path(__file__).resolve().parents[1] / "data" / "opencrg"
# ISO 8608:2016, Table 3: class limits of G_d(n0) [1e-6 m^3] (lower, upper).
ISO_TABLE = {
    "A": (0, 32),
    "B": (32, 128),
    "C": (128, 512),
    "D": (512, 2048),
    "E": (2048, 8192),
    "F": (8192, 32768),
    "G": (32768, 131072),
    "H": (131072, math.inf),
}


def _spectrum(capsys, *argv):
    code = main(["road-spectrum", *argv, "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out)


def test_class_limits_are_the_standards():
    for c, (lower, upper) in class_bounds().items():
        assert (lower, upper) == pytest.approx(tuple(x * 1e-6 for x in ISO_TABLE[c]))
        assert iso8608_class(ISO8608_CLASSES[c]) == c
        if lower > 0:
            assert iso8608_class(lower) == c
            assert iso8608_class(lower * (1 - 1e-9)) == chr(ord(c) - 1)
    with pytest.raises(ValueError, match="roughness"):
        iso8608_class(0.0)


def _profile_crg(tmp_path, profile: SampledProfile) -> Path:
    """The profile on both long sections of a 2 m wide straight CRG, data kept as written."""
    z = np.repeat(profile.height_samples[:, None], 2, axis=1)
    du = float(profile.distance[1] - profile.distance[0])
    path = tmp_path / "profile.crg"
    pycrg.write(path, z, du, np.array([-1.0, 1.0]), 0.0, mods={})
    return path


@pytest.mark.parametrize(("road_class", "seed"), [("C", 0), ("C", 1), ("E", 2)])
def test_crg_of_an_iso8608_profile_is_classified_as_its_class(tmp_path, capsys, road_class, seed):
    # 400 m at 5 cm, PSD exactly G_d(n0) (n/n0)^-2 per frequency bin on 0.011-2.83 cycles/m.
    profile = iso8608_profile(road_class, 400.0, dx=0.05, seed=seed)
    data = _spectrum(capsys, "--crg", str(_profile_crg(tmp_path, profile)))
    assert [t["name"] for t in data["tracks"]] == ["v = -1.000 m", "v = +1.000 m"]
    for track in data["tracks"]:
        assert track["iso8608_class"] == road_class
        # Welch with 2 segments, fitted over 23 third-octave bands: a few percent of scatter.
        # A factor 2 (one- vs two-sided PSD) or 2 pi (cycles vs radians) would fail this.
        assert track["roughness_m3"] == pytest.approx(ISO8608_CLASSES[road_class], rel=0.15)
        assert track["waviness"] == pytest.approx(2.0, abs=0.1)
        assert track["fit_band_cycles_m"] == pytest.approx([0.011, 2.83], rel=1e-3)


def test_csv_and_crg_of_one_profile_agree(tmp_path, capsys):
    profile = iso8608_profile("D", 400.0, dx=0.05, seed=4)
    csv = tmp_path / "profile.csv"
    profile.to_csv(csv)
    from_csv = _spectrum(capsys, "--csv", str(csv))["tracks"]
    from_crg = _spectrum(capsys, "--crg", str(_profile_crg(tmp_path, profile)))["tracks"]
    assert [t["name"] for t in from_csv] == ["profile"]
    # The CRG holds the heights in single precision.
    for key in ("roughness_m3", "waviness"):
        assert from_crg[0][key] == pytest.approx(from_csv[0][key], rel=1e-5)


def test_fitted_waviness_follows_the_profile():
    profile = iso8608_profile("B", 400.0, dx=0.05, seed=5, waviness=2.6)
    spectrum = track_spectrum("steep", profile.height_samples, 0.05)
    assert spectrum.waviness == pytest.approx(2.6, abs=0.1)
    assert spectrum.roughness_m3 == pytest.approx(ISO8608_CLASSES["B"], rel=0.15)


def test_short_record_fits_within_what_it_resolves():
    # 20 m at 1 cm: one Welch segment, the fit from 2/20 = 0.1 cycles/m on.
    profile = iso8608_profile("C", 100.0, dx=0.01, seed=6)
    heights = profile.height_samples[:2001]
    spectrum = track_spectrum("short", heights, 0.01)
    assert spectrum.fit_band == pytest.approx((0.1, 2.83), rel=1e-3)
    assert spectrum.iso8608_class == "C"


def test_lateral_positions_and_figure(tmp_path, capsys):
    path = DATA / "handmade_straight.crg"
    # 22 m at 1 m: 23 samples per long section.
    assert main(["road-spectrum", "--crg", str(path)]) == 2
    assert "track 'v = -1.500 m': needs at least 64 samples" in capsys.readouterr().err
    profile = iso8608_profile("C", 400.0, dx=0.05, seed=7)
    crg = _profile_crg(tmp_path, profile)
    figure = tmp_path / "spectrum.png"
    data = _spectrum(capsys, "--crg", str(crg), "--lateral=-0.5,0.25", "--plot", str(figure))
    assert [t["name"] for t in data["tracks"]] == ["v = -0.500 m", "v = +0.250 m"]
    assert data["files"] == [str(figure)] and figure.stat().st_size > 10_000
    assert main(["road-spectrum", "--crg", str(crg), "--lateral=3"]) == 2
    assert "outside the surface" in capsys.readouterr().err


def test_bad_input_is_an_error(tmp_path, capsys, examples_dir):
    assert main(["road-spectrum", "--csv", str(examples_dir / "data" / "pothole.csv")]) == 2
    assert "track 'pothole': needs at least 64 samples" in capsys.readouterr().err
    assert main(["road-spectrum", "--csv", str(tmp_path / "none.csv")]) == 2
    assert "none.csv" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,height_m\n0,0\n1,nan\n")
    assert main(["road-spectrum", "--csv", str(bad)]) == 2
    assert "line 3" in capsys.readouterr().err
    csv = tmp_path / "ok.csv"
    iso8608_profile("C", 100.0, seed=1).to_csv(csv)
    assert main(["road-spectrum", "--csv", str(csv), "--lateral", "0"]) == 2
    assert "--lateral applies to --crg only" in capsys.readouterr().err
    flat = tmp_path / "flat.csv"
    SampledProfile(np.arange(200) * 0.05, np.zeros(200)).to_csv(flat)
    assert main(["road-spectrum", "--csv", str(flat)]) == 2
    assert "flat" in capsys.readouterr().err


@pytest.mark.parametrize(
    "heights",
    [np.full(10000, 0.1), 0.01 * np.arange(10000) * 0.05, 3.0 - 0.02 * np.arange(10000) * 0.05],
    ids=["flat at 0.1 m", "rising 1 %", "falling from 3 m"],
)
def test_a_profile_without_roughness_has_no_class(tmp_path, capsys, heights):
    """Flat or linear tracks leave only the rounding of their heights after the detrending:
    no class A with a waviness fitted to that noise."""
    csv = tmp_path / "smooth.csv"
    SampledProfile(np.arange(heights.size) * 0.05, heights).to_csv(csv)
    assert main(["road-spectrum", "--csv", str(csv)]) == 2
    assert "track 'smooth' has no roughness" in capsys.readouterr().err
    # The same trend with a real (class A) roughness on it is classified, and as class A.
    rough = heights + iso8608_profile("A", 500.0, dx=0.05, seed=7).height_samples[: heights.size]
    assert track_spectrum("rough", rough, 0.05).iso8608_class == "A"


def test_a_profile_above_class_h_lies_outside_the_classes(tmp_path, capsys):
    """Heights a thousand times too large (millimetres read as metres): G_d a million times
    above class H is refused, where class H itself (open-ended in ISO 8608) still classifies."""
    profile = iso8608_profile("H", 400.0, dx=0.05, seed=8)
    assert track_spectrum("H", profile.height_samples, 0.05).iso8608_class == "H"
    csv = tmp_path / "millimetres.csv"
    SampledProfile(profile.distance, 1e3 * profile.height_samples).to_csv(csv)
    assert main(["road-spectrum", "--csv", str(csv)]) == 2
    err = capsys.readouterr().err
    assert "outside the ISO 8608 classes" in err and "0.524 m^3" in err


def test_track_too_short_for_the_iso_band():
    # 0.2 m at 1 mm resolves nothing below 10 cycles/m, above the ISO band.
    heights = np.sin(np.arange(200) * 0.3)
    with pytest.raises(ValueError, match="'tiny': 0 third-octave bands .* too short"):
        track_spectrum("tiny", heights, 0.001)


@pytest.mark.slow  # three shaping-filter fits of the Belgian block
def test_out_writes_the_table_random_road_reads(tmp_path, capsys):
    """road-spectrum --out -> --road-psd: a measured road in every analysis in two commands."""
    from regen_suspension.roads.shaping import RoadSpectrum

    root = Path(__file__).resolve().parents[2]
    candidates = [root / "examples" / "data", root.parent / "shared" / "data" / "opencrg"]
    crg = next(
        (c / "belgian_block.crg" for c in candidates if (c / "belgian_block.crg").exists()), None
    )
    if crg is None:
        pytest.skip("the Belgian block surface is neither shipped nor in ../shared")
    out = tmp_path / "bb"
    assert main(["road-spectrum", "--crg", str(crg), "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    table = RoadSpectrum.from_file(out / "road_psd.csv")
    assert list(table.table_psd) == data["psd_table"]["psd_m3"]
    assert RoadSpectrum.from_file(out / "road_spectrum.json").table_n == table.table_n
    assert main(["road-spectrum", "--crg", str(crg), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    for source in ("road_psd.csv", "road_spectrum.json"):
        argv = ["random-road", "--road-psd", str(out / source), "--speed", "20", "--json"]
        assert main(argv) == 0
        result = json.loads(capsys.readouterr().out)
        assert result["road"]["road_psd"]["table_rows"] == len(table.table_n)
        assert result["road"]["shaping_filter"]["max_psd_error"] > 0.0
        assert all(p > 0.0 for p in result["harvested_power_w"])
    # The measured spectrum's metrics against a direct integral of the table itself (the
    # filter misses its sharp cobble peak by up to 20 %, the metrics by far less).
    from spectral_reference import spectral_covariance

    from regen_suspension.model import VehicleModel
    from regen_suspension.random_road import RoadSpec, random_road_response
    from regen_suspension.vehicle import paper_vehicle

    model = VehicleModel(paper_vehicle())
    spec = RoadSpec(None, 20.0, tracks="independent", road_psd=table)
    res = random_road_response(model, spec)
    assert res.road["shaping_filter"]["max_psd_error"] < 0.2
    exact = np.diag(spectral_covariance(model, spec, ["travel_rate_1", "heave_acc_Wk"]))
    share = model.vehicle.units[0].load_share
    expected = share * model.wheel_damping[0] * exact[0]
    assert res.harvested_power_w[0] == pytest.approx(expected, rel=5e-3)
    assert res.ride["rms_weighted_acceleration_m_s2"] == pytest.approx(exact[1] ** 0.5, rel=5e-3)
    argv = ["random-road", "--road-psd", str(out / "road_psd.csv"), "--speed", "20"]
    assert main([*argv, "--waviness", "2.5"]) == 2
    assert main(["random-road", "--road-class", "C", *argv[1:]]) == 2


def test_resampling_a_tiny_spacing_is_refused_before_allocating(tmp_path, capsys):
    """A 1e-7 m step in a 500 m profile once allocated 5e9 samples without asking."""
    path = tmp_path / "fine.csv"
    path.write_text("distance_m,height_m\n0,0\n1e-7,0.001\n500,0.002\n")
    assert main(["road-spectrum", "--csv", str(path)]) == 2
    err = capsys.readouterr().err
    assert "smallest spacing 1e-07 m (5e+09 samples) needs about" in err and "GiB" in err
