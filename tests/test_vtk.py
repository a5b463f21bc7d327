"""ParaView export: the VTU and XDMF files read back with meshio against ModalResult."""
import meshio
import numpy as np
import pytest

import ujfe
from ujfe.analysis.energy import CLASSES
from ujfe.errors import InputError
from ujfe.io.vtk import ANIMATION_FRAMES, export_vtu, export_xdmf_animation


@pytest.fixture(scope="module")
def case1():
    model = ujfe.load_case("case1", alpha_deg=20.0, psi_deg=30.0)   # no symmetry to hide a swap
    return model, model.modal(8)


def test_vtu_holds_mesh_components_and_every_mode(case1, tmp_path):
    model, result = case1
    data = meshio.read(export_vtu(model, result, tmp_path / "case1.vtu"))
    np.testing.assert_array_equal(data.points, model.mesh.nodes)
    np.testing.assert_array_equal(data.cells_dict["line"], model.mesh.elements)
    names = [n.split(":", 1)[1] for n in data.field_data if n.startswith("component:")]
    component = data.cell_data["component"][0]
    assert [names[c] for c in component] == list(model.mesh.part)
    assert [int(data.field_data[f"component:{n}"][0]) for n in names] == list(range(len(names)))
    for k in range(8):
        np.testing.assert_array_equal(data.point_data[f"mode{k + 1:03d}_displacement"],
                                      result.shapes[:, :3, k])
        np.testing.assert_array_equal(data.point_data[f"mode{k + 1:03d}_rotation"],
                                      result.shapes[:, 3:, k])
    np.testing.assert_array_equal(data.field_data["frequencies_hz"], result.frequencies_hz)
    codes = {int(data.field_data[f"class:{c}"][0]): c for c in CLASSES}
    assert [codes[c] for c in data.field_data["class_codes"]] == list(result.classes)


def test_xdmf_animates_one_period_of_the_mode(case1, tmp_path):
    model, result = case1
    path = export_xdmf_animation(model, result, 3, tmp_path / "case1_mode003.xdmf")
    assert [p.name for p in tmp_path.iterdir()] == ["case1_mode003.xdmf"]   # one file, no tmp
    with meshio.xdmf.TimeSeriesReader(str(path)) as reader:
        points, _ = reader.read_points_cells()
        steps = [reader.read_data(k) for k in range(reader.num_steps)]
    assert len(steps) == ANIMATION_FRAMES
    period = 1.0 / result.frequencies_hz[2]
    np.testing.assert_allclose([t for t, _, _ in steps], np.arange(ANIMATION_FRAMES) / ANIMATION_FRAMES
                               * period, rtol=1e-12)
    quarter = steps[ANIMATION_FRAMES // 4][1]
    np.testing.assert_allclose(quarter["displacement"], result.shapes[:, :3, 2], rtol=1e-12, atol=0)
    np.testing.assert_allclose(quarter["rotation"], result.shapes[:, 3:, 2], rtol=1e-12, atol=0)
    with pytest.raises(InputError, match=r"animate: a mode number in \[1, 8\]"):
        export_xdmf_animation(model, result, 9, tmp_path / "x.xdmf")


def test_cli_vtu_export_and_its_one_line_errors(cli, tmp_path):
    code, out, err = cli("export", "case1", "--format", "vtu", "--modes", "6", "--animate", "4",
                         "--out", str(tmp_path / "vtk"))
    assert (code, err) == (0, "")
    assert out.split() == [str(tmp_path / "vtk" / "case1.vtu"),
                           str(tmp_path / "vtk" / "case1_mode004.xdmf")]
    assert len(meshio.read(tmp_path / "vtk" / "case1.vtu").field_data["frequencies_hz"]) == 6
    for args, message in (
            (["--format", "vtu", "--modes", "6", "--animate", "7"],
             "animate: a mode number in [1, 6] (the modes solved), got 7"),
            (["--format", "vtu", "--modes", "0"], "modes: an integer in [1, 220], got 0"),
            (["--format", "mtx", "--modes", "3"],
             "modes, animate: only with --format vtu, got --format mtx")):
        out_dir = tmp_path / "bad"
        assert cli("export", "case1", *args, "--out", str(out_dir)) == (2, "", message + "\n")
        assert not out_dir.exists()


def test_a_failed_write_leaves_no_file(case1, tmp_path, monkeypatch):
    """The VTU is finished (field data added) in a temporary file: a failure midway leaves
    neither a half-written target nor the temporary file."""
    model, result = case1

    def fail(path, fields):
        raise OSError("disk full")

    monkeypatch.setattr("ujfe.io.vtk.add_field_data", fail)
    with pytest.raises(InputError, match=r"^out: a writable path, got .*case1\.vtu' \(disk full\)$"):
        export_vtu(model, result, tmp_path / "case1.vtu")
    assert list(tmp_path.iterdir()) == []


def test_cli_vtu_export_is_one_set(cli, tmp_path, monkeypatch):
    """The VTU and its XDMF animation are written together: a failure writing the animation
    leaves no VTU either."""
    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(meshio.xdmf, "TimeSeriesWriter", fail)
    out_dir = tmp_path / "vtk"
    code, _, err = cli("export", "case1", "--format", "vtu", "--modes", "6", "--out", str(out_dir))
    assert code == 2 and err.endswith("(No space left on device)\n")
    assert list(out_dir.iterdir()) == []
