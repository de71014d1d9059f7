"""Single-frame detection (thesis §3.1) on frames drawn here with anti-aliased cv2.circle."""

import cv2
import numpy as np
import pytest

from fixtures.drawing import CAMERA, FACING, GREEN, PLATE, RED, draw, hsv_bgr, plate_frame, project
from spotcal.core.camera import project_px
from spotcal.detect.frame import detect_frame
from spotcal.detect.recognise import number_dots
from spotcal.detect.threshold import box_mask, to_hsv
from spotcal.session.model import Detection, HSVBox

DETECTION = Detection()


@pytest.mark.parametrize("h_deg, passes", [(0, True), (10, True), (356, True), (30, False), (340, False), (180, False)])
def test_red_box_wraps_through_zero(h_deg, passes):
    """Table 3's red box hc 20..350 is the band through 0: h >= 350 or h <= 20 (docs/session-format.md)."""
    hsv = to_hsv(np.uint8([[hsv_bgr(h_deg, 170, 130)]]))
    assert bool(box_mask(hsv, DETECTION.red)[0, 0]) is passes


def test_hue_box_is_in_degrees():
    box = HSVBox((100, 140), (0, 255), (0, 255))
    hues = np.arange(0, 360, 2)
    hsv = to_hsv(np.uint8([[hsv_bgr(h, 200, 200) for h in hues]]))
    passed = hues[box_mask(hsv, box)[0] > 0]
    assert passed.min() == 100 and passed.max() == 140


def test_numbering_is_counter_clockwise_from_red_as_seen_from_camera():
    """Eq. 5-7 with the plate frame of Fig. 7: dot 1 red, 2..4 at +90° steps about plate z."""
    for spin in np.linspace(0, 2 * np.pi, 7, endpoint=False):
        rvec = cv2.Rodrigues(cv2.Rodrigues(FACING)[0] @ cv2.Rodrigues(np.array([0, 0, spin]))[0])[0]
        truth = project(rvec, (0.02, -0.03, 0.9))
        shuffled = truth[[3, 1, 2]]
        order = number_dots(truth[0], shuffled)
        np.testing.assert_array_equal(shuffled[order], truth[1:])


def test_clean_frame_gives_numbered_dots_to_a_fiftieth_of_a_pixel():
    image, truth = plate_frame()
    result = detect_frame(image, DETECTION, CAMERA, PLATE)
    assert result.status == "ok", result.reason
    assert np.abs(result.dots_px - truth).max() < 0.05
    assert result.regions == 4 and np.all(result.sizes > 100)


def test_sub_pixel_accuracy_over_random_offsets():
    rng = np.random.default_rng(3)
    errors = []
    for _ in range(12):
        image, truth = plate_frame(
            FACING + rng.normal(0, 0.2, 3), (rng.uniform(-0.15, 0.15), rng.uniform(-0.05, 0.2), rng.uniform(0.7, 1.2))
        )
        result = detect_frame(image, DETECTION, CAMERA, PLATE)
        assert result.status == "ok", result.reason
        errors.append(np.linalg.norm(result.dots_px - truth, axis=1))
    assert np.median(errors) < 0.03 and np.max(errors) < 0.1


def test_centre_is_the_projected_plate_centre_and_the_mean_differs_under_perspective():
    rvec, tvec = FACING + np.array([0.5, 0.3, 0]), np.array([0.0, 0.0, 0.5])
    image, _ = plate_frame(rvec, tvec)
    result = detect_frame(image, DETECTION, CAMERA, PLATE)
    centre = cv2.projectPoints(np.zeros((1, 3)), rvec, tvec, CAMERA.matrix, CAMERA.dist_coeffs)[0].ravel()
    assert np.linalg.norm(result.centre_px - centre) < 0.05
    assert np.linalg.norm(result.centre_mean_px - centre) > 0.2


def test_size_filter_drops_specks_and_blobs():
    image, truth = plate_frame()
    draw_on = [(100, 100, 2.0, GREEN), (200, 450, 30.0, GREEN), (650, 80, 2.0, RED)]  # 13 px, 2800 px, 13 px
    for u, v, r, colour in draw_on:
        cv2.circle(image, (u, v), int(r), colour, -1)
    result = detect_frame(image, DETECTION, CAMERA, PLATE)
    assert result.status == "ok" and result.regions == 4
    assert np.abs(result.dots_px - truth).max() < 0.05


def test_more_than_max_count_regions_rejects_the_frame():
    image, _ = plate_frame()
    for k in range(8):
        cv2.circle(image, (40 + 60 * k, 520), 5, GREEN, -1)
    many = detect_frame(image, Detection(max_count=11), CAMERA, PLATE)
    assert many.status == "too_many_regions" and many.regions == 12
    assert detect_frame(image, Detection(max_count=12), CAMERA, PLATE).status != "too_many_regions"


def test_missing_colours_are_named():
    image, truth = plate_frame()
    assert detect_frame(draw(truth[:3]), DETECTION, CAMERA, PLATE).status == "missing_green"
    assert detect_frame(draw(truth, (GREEN,) * 4), DETECTION, CAMERA, PLATE).status == "missing_red"


def test_geometry_picks_the_true_red_over_a_stray_one_nearer_in_size():
    """The thesis's size rule alone would take the stray red: its size equals the greens'."""
    truth = project(FACING, (0.0, 0.05, 1.0))
    image = draw(truth[1:], colours=(GREEN,) * 3)
    image = np.maximum(image, draw(truth[:1], colours=(RED,), radius_px=6.5))
    image = np.maximum(image, draw([(150.0, 400.0)], colours=(RED,)))
    result = detect_frame(image, DETECTION, CAMERA, PLATE)
    assert result.status == "ok", result.reason
    assert len(result.steps.candidates) > 1 and result.steps.candidates[0].status == "not_a_square"
    assert np.abs(result.dots_px - truth).max() < 0.1


def test_a_red_object_off_the_square_alone_is_not_a_square():
    truth = project(FACING, (0.0, 0.05, 1.0))
    stray = np.vstack([[[300.0, 120.0]], truth[1:]])
    assert detect_frame(draw(stray), DETECTION, CAMERA, PLATE).status == "not_a_square"


def test_unreadable_and_wrong_size():
    assert detect_frame(None, DETECTION, CAMERA, PLATE).status == "unreadable"
    image, _ = plate_frame()
    assert detect_frame(image[:480, :640], DETECTION, CAMERA, PLATE).status == "wrong_size"


def test_testing_mode_shows_every_step_and_why_candidates_failed():
    from spotcal.detect.testing import explain_frame

    truth = project(FACING, (0.0, 0.05, 1.0))
    image = np.maximum(draw(truth), draw([(150.0, 400.0)], colours=(RED,)))
    explanation = explain_frame(image, DETECTION, CAMERA, PLATE)
    assert list(explanation.images) == [
        "frame",
        "threshold: green box",
        "threshold: red box",
        "regions (grey: outside the size range)",
        "candidates tried",
        "numbered dots",
    ]
    assert explanation.images["threshold: red box"].shape == image.shape[:2]
    assert any("accepted" in note for note in explanation.notes)
    assert explanation.result.status == "ok" and explanation.zoom is not None
    assert explain_frame(None, DETECTION, CAMERA, PLATE).notes[0].startswith("unreadable")


def test_dot_centres_are_the_centroids_of_the_dot_images():
    """The contract the calibration relies on (calibrate.refine.dot_images moves centroids to the
    images of the dot centres): on the simulator's exact inverse rendering with fine anti-aliasing,
    noise-free, the detected centre of every dot is its image's centroid, not its centre's image."""
    from scipy.spatial.transform import Rotation

    from spotcal.calibrate.refine import dot_images
    from spotcal.core.plate import DOT_RADIUS_M
    from spotcal.core.transforms import Transform
    from spotcal.sim import render

    rng = np.random.default_rng(5)
    errors, moves = [], []
    for _ in range(3):
        turn = Rotation.from_rotvec([np.pi, 0, 0]) * Rotation.from_rotvec(
            np.r_[rng.normal(scale=0.25, size=2), rng.uniform(-3, 3)]
        )
        where = [rng.uniform(-0.2, 0.2), rng.uniform(-0.15, 0.15), rng.uniform(1.0, 1.2)]
        plate_in_camera = Transform.from_rotation_translation(turn.as_matrix(), where, "plate", "camera")
        image = np.full((CAMERA.height, CAMERA.width, 3), 60.0, np.float32)
        render.draw_plate(image, CAMERA, PLATE, render.PoseView(plate_in_camera, None, (True,) * 4, None), 16, False)
        result = detect_frame(cv2.convertScaleAbs(image), DETECTION, CAMERA, PLATE)
        assert result.status == "ok"
        move, _ = dot_images(plate_in_camera.matrix[None], CAMERA, PLATE.dots_in_plate_m, DOT_RADIUS_M)
        centres = project_px(CAMERA, plate_in_camera.apply(PLATE.dots_in_plate_m))
        errors.append(result.dots_px - centres - move[0])
        moves.append(move[0])
    assert np.sqrt(np.mean(np.square(errors))) < 0.006
    assert np.sqrt(np.mean(np.square(errors))) < 0.5 * np.sqrt(np.mean(np.square(moves)))


def test_testing_mode_figure_hides_the_axes_it_does_not_draw_without_changing_a_pixel():
    """The steps' panels hide their x and y axis (no ticks made at each draw): the PNG is the same
    byte for byte as with the axes only turned off, as before."""
    import io

    import matplotlib.pyplot as plt

    from spotcal.core.figures import DPI
    from spotcal.detect.plots import plot_explanation
    from spotcal.detect.testing import explain_frame

    explanation = explain_frame(draw(project(FACING, (0.0, 0.05, 1.0))), DETECTION, CAMERA, PLATE)

    def png(axes_shown: bool) -> bytes:
        fig = plot_explanation(explanation, "steps")
        for ax in fig.axes:
            assert not ax.axison and not ax.xaxis.get_visible() and not ax.yaxis.get_visible()
            ax.xaxis.set_visible(axes_shown)
            ax.yaxis.set_visible(axes_shown)
        out = io.BytesIO()
        fig.savefig(out, dpi=DPI, metadata={"Software": None})
        plt.close(fig)
        return out.getvalue()

    assert png(False) == png(True)
