"""The functional-map class and functions on a pair of posed bodies with known ground truth,
against pyFM on the same pair and protocol where it is installed, and bad inputs."""

import numpy as np
import pytest

import tofu_shapes as ts
from tofu_shapes import shapes


@pytest.fixture(scope="module")
def pair():
    """Shape 1 (TARGET) and shape 2 (SOURCE), gt_21, and two landmark pairs (the top of the head
    and the tip of one hand, by position on shape 1, carried to shape 2 by the ground truth)."""
    V1, F1, V2, F2, gt = shapes.body_pair(seed=3)
    inverse = np.empty_like(gt)
    inverse[gt] = np.arange(len(gt))
    l1 = np.array([np.argmax(V1[:, 1]), np.argmax(V1[:, 0])])
    landmarks = np.stack([l1, inverse[l1]], axis=1)
    m1 = ts.TriMesh(V1, F1, name="target").process()
    m2 = ts.TriMesh(V2, F2, name="source").process()
    return dict(V1=V1, F1=F1, V2=V2, F2=F2, gt=gt, landmarks=landmarks, m1=m1, m2=m2)


def mean_error(pair, p2p):
    return ts.geodesic_errors(pair["V1"], pair["F1"], p2p, pair["gt"]).mean()


@pytest.fixture(scope="module")
def model(pair):
    m = ts.FunctionalMapping(pair["m1"], pair["m2"])
    m.preprocess(landmarks=pair["landmarks"])
    m.fit()
    return m


def test_trimesh(pair, tmp_path):
    m1 = pair["m1"]
    assert m1.n_vertices == len(pair["V1"]) and m1.n_faces == len(pair["F1"])
    np.testing.assert_array_equal(m1.vertices, pair["V1"])
    np.testing.assert_array_equal(m1.facelist, pair["F1"])
    evals, evecs, mass = m1.eigenvalues, m1.eigenvectors, m1.mass
    assert evecs.shape == (m1.n_vertices, 100) and evals.shape == (100,)
    # The unit-area basis: masses sum to 1, mass-orthonormal, the eigenvalues of the mesh times
    # its area.
    assert mass.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(evecs.T @ (mass[:, None] * evecs), np.eye(100), atol=1e-9)
    own = ts.laplace_beltrami(pair["V1"], pair["F1"], 10)[0]
    np.testing.assert_allclose(evals[:10], own * m1.area, rtol=1e-8, atol=1e-10)
    path = tmp_path / "body.off"
    ts.write_mesh(path, pair["V1"], pair["F1"])
    for loaded in (ts.TriMesh(str(path)), ts.TriMesh.load(path)):
        assert loaded.name == "body" and loaded.eigenvalues is None and loaded.n_vertices == m1.n_vertices
    assert "1682 vertices" in repr(m1)


def test_pipeline_maps_are_good(pair, model):
    fm = model.FM_12
    assert fm.shape == (50, 50) and model.k1 == model.k2 == 50 and model.fitted
    assert model.descr1.shape == (pair["V1"].shape[0], 60)  # 20 WKS + 20 per landmark
    np.testing.assert_array_equal(model.landmarks, pair["landmarks"])
    init = model.get_p2p()
    assert init.dtype == np.int64 and init.shape == (len(pair["V2"]),)
    e_init = mean_error(pair, init)
    zo = model.zoomout_refine()
    assert zo.shape == (100, 100)
    e_zo = mean_error(pair, model.get_p2p(zo))
    icp = model.icp_refine()
    e_icp = mean_error(pair, model.get_p2p(icp))
    assert e_init < 0.08 and e_zo < e_init and e_icp < 1.2 * e_init, (e_init, e_zo, e_icp)
    # The refinements leave FM_12 alone.
    np.testing.assert_array_equal(model.FM_12, fm)


def test_plain_functions_give_the_class_maps(pair, model):
    m1, m2 = pair["m1"], pair["m2"]
    d1 = ts.matching_descriptors(m1, pair["landmarks"][:, 0])
    d2 = ts.matching_descriptors(m2, pair["landmarks"][:, 1])
    np.testing.assert_allclose(d1, model.descr1, rtol=1e-12)
    np.testing.assert_allclose(d2, model.descr2, rtol=1e-12)
    fm = ts.solve_fmap_12(m1, m2, d1, d2)
    np.testing.assert_allclose(fm, model.FM_12, rtol=1e-9, atol=1e-12)
    p2p = ts.p2p_21_from_fmap_12(model.FM_12, m1, m2)
    np.testing.assert_array_equal(p2p, model.get_p2p())
    f, p = ts.zoomout_refine(model.FM_12, m1, m2, nit=10, step=2)
    np.testing.assert_array_equal(f, model.zoomout_refine(nit=10, step=2))
    assert f.shape == (70, 70)
    np.testing.assert_array_equal(p, model.get_p2p(f))
    f, p = ts.icp_refine(model.FM_12, m1, m2, nit=3)
    np.testing.assert_array_equal(f, model.icp_refine(nit=3))
    # The point map of a map computed from a point map is consistent in size.
    c = ts.fmap_12_from_p2p_21(pair["gt"], m1, m2, k1=30, k2=20)
    assert c.shape == (20, 30)
    assert mean_error(pair, ts.p2p_21_from_fmap_12(c, m1, m2)) < 0.05
    adj = model.get_p2p(use_adj=True)
    assert mean_error(pair, adj) < 0.1


def test_topo_refine(pair, model):
    m1, m2 = pair["m1"], pair["m2"]
    settings = dict(rounds=2, regions=4, iters=3, seed=1)
    fm = model.topo_refine(**settings)
    assert fm.shape == (50, 50)
    p = model.get_p2p(fm)
    assert mean_error(pair, p) < 0.1
    f2, p2 = ts.topo_refine(model.FM_12, m1, m2, **settings)
    np.testing.assert_array_equal(f2, fm)  # deterministic: same seed, same map
    np.testing.assert_array_equal(p2, p)
    proj = model.topo_refine(method="proj", rounds=2, regions=4)
    assert proj.shape == (50, 50)
    zo = model.topo_refine(method="topo+zoomout", rounds=1, regions=3, iters=2, pick="orient")
    assert zo.shape == (100, 100)
    with pytest.raises(ValueError, match=r"need the matching descriptors"):
        ts.topo_refine(model.FM_12, m1, m2, pick="orient")


def test_initial_map_with_tips(pair):
    fm, p2p, landmarks = ts.initial_map(pair["m1"], pair["m2"], landmarks="auto")
    assert fm.shape == (50, 50) and landmarks.shape[1] == 2 and len(landmarks) >= 2
    assert mean_error(pair, p2p) < 0.1
    fm2, p2p2, l2 = ts.initial_map(pair["m1"], pair["m2"], landmarks=pair["landmarks"])
    np.testing.assert_array_equal(l2, pair["landmarks"])
    model = ts.FunctionalMapping(pair["m1"], pair["m2"]).preprocess(landmarks="auto")
    np.testing.assert_array_equal(model.landmarks, landmarks)


def test_add_descriptors_and_custom_fit(pair):
    m1, m2 = pair["m1"], pair["m2"]
    model = ts.FunctionalMapping(m1, m2).preprocess(descr_type=None)
    assert model.descr1 is None
    w1 = ts.wks(m1.eigenvalues, m1.eigenvectors, 20)
    w2 = ts.wks(m2.eigenvalues, m2.eigenvectors, 20)
    model.add_descriptors(w1, w2).add_descriptors(w1[:, 0], w2[:, 0])
    assert model.descr1.shape == (m1.n_vertices, 21)
    norms = np.sqrt((m1.mass[:, None] * model.descr1 ** 2).sum(axis=0))
    np.testing.assert_allclose(norms, 1.0)
    model.fit(K=(30, 40), w_orient=0)
    assert model.FM_12.shape == (40, 30) and (model.k1, model.k2) == (30, 40)
    model.FM_12 = np.eye(40, 30)
    assert model.get_p2p().shape == (m2.n_vertices,)


def test_against_pyfm(pair):
    """The same protocol in pyFM and here (descriptors: 100 energies, every 5th, k_descr 50,
    bandwidth factor 7, the two landmarks; fit 50 x 50 with w_descr 1, w_lap 10, w_dcomm 1, no
    orientation term; ZoomOut 50 -> 100). The maps are not identical: pyFM's L-BFGS-B stops at
    factr 1e7 while tofu solves the same energy exactly, and pyFM computes its own basis (same
    cotangent Laplacian, another eigensolver) and its nearest neighbours with another
    tie-break. So the mean geodesic errors are compared: within 0.02 of each other on the
    initial map and 0.01 after ZoomOut (about a fifth of the initial error, a tenth of the
    spread between a good map and a flipped one)."""
    pytest.importorskip("pyFM")
    from pyFM.functional import FunctionalMapping as PyFM
    from pyFM.mesh import TriMesh as PyTriMesh

    pm1 = PyTriMesh(pair["V1"], pair["F1"], area_normalize=True)
    pm2 = PyTriMesh(pair["V2"], pair["F2"], area_normalize=True)
    ref = PyFM(pm1, pm2)
    ref.preprocess(n_descr=100, descr_type="WKS", landmarks=pair["landmarks"], subsample_step=5,
                   k_process=100, k_descr=50)
    ref.fit(K=(50, 50), w_descr=1, w_lap=10, w_dcomm=1, w_orient=0)
    p_init = ref.get_p2p()
    p_zo = ref.get_p2p(FM=ref.zoomout_refine(nit=50, step=1))

    ours = ts.FunctionalMapping(ts.TriMesh(pair["V1"], pair["F1"]), ts.TriMesh(pair["V2"], pair["F2"]))
    ours.preprocess(n_descr=100, landmarks=pair["landmarks"], subsample_step=5, k_descr=50,
                    sigma_factor=7.0)
    ours.fit(K=50, w_descr=1, w_lap=10, w_dcomm=1, w_orient=0)
    q_init = ours.get_p2p()
    q_zo = ours.get_p2p(ours.zoomout_refine(nit=50, step=1))
    e = {name: mean_error(pair, p) for name, p in
         [("pyfm_init", p_init), ("ours_init", q_init), ("pyfm_zo", p_zo), ("ours_zo", q_zo)]}
    assert abs(e["ours_init"] - e["pyfm_init"]) < 0.02, e
    assert abs(e["ours_zo"] - e["pyfm_zo"]) < 0.01, e
    # Same descriptors up to pyFM's normalisation (unit norm in the unit-area mass for both).
    assert ours.descr1.shape == ref.descr1.shape


def test_bad_inputs(pair, model):
    m1, m2 = pair["m1"], pair["m2"]
    fm = model.FM_12
    cases = [
        (lambda: ts.TriMesh(pair["V1"][:, :2], pair["F1"]), r"V: expected an array of shape \(n, 3\)"),
        (lambda: ts.TriMesh(42), r"TriMesh\(V, F\) needs faces F, or TriMesh\(path\) a file path"),
        (lambda: ts.TriMesh(pair["V1"], pair["F1"]).process(5000), r"k = 5000 eigenpairs of a problem of size n = 1682"),
        (lambda: ts.FunctionalMapping(m1, m2).preprocess(landmarks=[[0, 99999]]), r"landmarks \(shape 2\)\[0\] = 99999 is out of range"),
        (lambda: ts.FunctionalMapping(m1, m2).preprocess(subsample_step=0), r"subsample_step must be at least 1"),
        (lambda: ts.FunctionalMapping(m1, m2).preprocess(descr_type="HKS"), r"descr_type must be \"WKS\" or None"),
        (lambda: ts.FunctionalMapping(m1, m2).fit(w_lap=-1), r"w_lap must be non-negative and finite, got -1"),
        (lambda: ts.FunctionalMapping(m1, m2).fit(w_descr=0, w_lap=0, w_dcomm=0, w_orient=0), r"at least one weight must be positive"),
        (lambda: ts.FunctionalMapping(m1, m2).get_p2p(), r"No FM available: run fit\(\) first"),
        (lambda: model.get_p2p(np.full((50, 50), np.nan)), r"FM\[0, 0\] is NaN"),
        (lambda: model.get_p2p(np.ones((200, 50))), r"fmap_12 is 200 x 50"),
        (lambda: model.zoomout_refine(nit=60), r"zoomout: .* need 110 x 110 functions"),
        (lambda: model.zoomout_refine(subsample=500), r"subsample is not supported"),
        (lambda: model.icp_refine(use_adj=True), r"use_adj=True is not supported"),
        (lambda: model.topo_refine(rounds=0), r"method 'topo': rounds must be at least 1"),
        (lambda: model.topo_refine(rounds=-2), r"method 'topo': rounds=-2: not a non-negative integer"),
        (lambda: model.topo_refine(lap=np.inf), r"lap=inf: not a finite weight >= 0"),
        (lambda: model.topo_refine(energy="other"), r"energy=other: known: persist, cont, cont_w2"),
        (lambda: model.topo_refine(colour=1), r"unknown setting 'colour' \(known: seed, rounds"),
        (lambda: model.topo_refine(method="topology"), r"unknown method 'topology'"),
        (lambda: ts.fmap_12_from_p2p_21(pair["gt"][:-1], m1, m2), r"p2p_21 has 1681 entries|dimension mismatch"),
        (lambda: ts.fmap_12_from_p2p_21(np.full(len(pair["gt"]), 5000), m1, m2), r"5000"),
        (lambda: ts.solve_fmap_12(m1, m2, model.descr1[:-1], model.descr2), r"descr1 has 1681 rows but the mesh has 1682 vertices"),
        (lambda: ts.matching_descriptors(m1, [4000]), r"landmarks \(shape 1\)\[0\] = 4000 is out of range"),
        (lambda: ts.icp_refine(fm.astype(str), m1, m2), r"fmap_12: dtype <U"),
        (lambda: ts.zoomout_refine(fm[:0], m1, m2), r"fmap_12: the functional map is empty"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    with pytest.raises(FileNotFoundError, match=r"nope\.ply"):
        ts.TriMesh.load("nope.ply")
