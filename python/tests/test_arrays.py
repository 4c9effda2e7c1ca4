"""Bad arrays get a TypeError or ValueError naming the argument, never a crash."""
import numpy as np
import pytest

import dd_opt


def test_wrong_dtype_is_a_type_error_naming_the_argument(cat):
    V, F = cat
    with pytest.raises(TypeError, match="V must have dtype float64, got float32"):
        dd_opt.uv(V.astype(np.float32), F)
    with pytest.raises(TypeError, match="F must have an integer dtype, got float64"):
        dd_opt.uv(V, F.astype(np.float64))
    with pytest.raises(TypeError, match="V must be a NumPy array, got list"):
        dd_opt.uv(V.tolist(), F)


def test_wrong_shape_is_a_value_error_with_both_shapes(cat):
    V, F = cat
    with pytest.raises(ValueError, match=r"V must have shape \(n, 3\), got \(%d, 2\)" % V.shape[0]):
        dd_opt.uv(V[:, :2].copy(), F)
    with pytest.raises(ValueError, match=r"F must have shape \(n, 3\), got \(%d,\)" % F.size):
        dd_opt.uv(V, F.ravel())


def test_non_contiguous_arrays_are_refused(cat):
    V, F = cat
    wide = np.zeros((V.shape[0], 6))
    wide[:, ::2] = V
    with pytest.raises(ValueError, match="V must be contiguous"):
        dd_opt.uv(wide[:, ::2], F)


def test_fortran_order_and_other_integer_types_give_the_same_result(cat):
    V, F = cat
    UV_c, s_c = dd_opt.uv(V, F, method="pn", records=False)
    UV_f, s_f = dd_opt.uv(np.asfortranarray(V), F.astype(np.uint16), method="pn", records=False)
    assert np.array_equal(UV_c, UV_f) and s_c["iterations"] == s_f["iterations"]


def test_byte_swapped_and_unaligned_arrays_read_their_values(cat):
    V, F = cat
    UV, s = dd_opt.uv(V, F, method="pn", records=False)
    swapped = V.astype(V.dtype.newbyteorder(">"))
    raw = np.frombuffer(b"\0" + V.tobytes(), dtype=np.float64, offset=1).reshape(V.shape)  # unaligned view
    assert not raw.flags.aligned
    for other_V, other_F in ((swapped, F.astype(">i8")), (raw, F)):
        other_UV, other_s = dd_opt.uv(other_V, other_F, method="pn", records=False)
        assert np.array_equal(UV, other_UV) and other_s["iterations"] == s["iterations"]


def test_nan_and_infinite_coordinates_are_named_with_their_position(cat):
    V, F = cat
    bad = V.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"V must be finite, got nan at \[7, 1\]"):
        dd_opt.uv(bad, F)
    bad[7, 1] = np.inf
    with pytest.raises(ValueError, match=r"V must be finite, got inf at \[7, 1\]"):
        dd_opt.uv(bad, F)


def test_out_of_range_indices_are_named(cat):
    V, F = cat
    bad = F.copy()
    bad[3, 2] = V.shape[0]
    with pytest.raises(ValueError, match=r"F\[3, 2\] = %d is outside \[0, %d\)" % (V.shape[0], V.shape[0])):
        dd_opt.uv(V, bad)
    bad[3, 2] = -1
    with pytest.raises(ValueError, match=r"F\[3, 2\] = -1 is outside"):
        dd_opt.uv(V, bad)


def test_mesh_reader_errors_name_the_file(tmp_path):
    path = tmp_path / "broken.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(dd_opt.MeshError, match="broken.obj"):
        dd_opt.read_mesh(path)
    with pytest.raises(ValueError):
        dd_opt.read_mesh(tmp_path / "missing.obj")


def test_read_write_round_trip(tmp_path, cat):
    V, F = cat
    dd_opt.write_obj(tmp_path / "cat.obj", V, F)
    V2, F2 = dd_opt.read_mesh(tmp_path / "cat.obj")
    assert np.array_equal(F, F2) and np.allclose(V, V2, rtol=1e-15, atol=0)
    dd_opt.write_vtu(tmp_path / "cat.vtu", V, F, point_data={"height": V[:, 1].copy()}, cell_data={"id": np.arange(len(F), dtype=np.float64)})
    assert (tmp_path / "cat.vtu").read_bytes().startswith(b"<?xml")
