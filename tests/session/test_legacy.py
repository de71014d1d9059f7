"""The FraDIA spots.cfg of thesis Appendix A.1 / Table 3 (issue 3 item 5). Bad files: test_bad_input.py."""

import pytest

from spotcal.session.legacy import read_legacy_config
from spotcal.session.model import Capture, Detection, HSVBox

# Thesis Appendix A.1, as printed (one key per line, section comments, "a" in centimetres).
THESIS_FILE = """#thresholding
#kropki zielone
hz_min=70
hz_max=112
sz_min=50
sz_max=210
vz_min=80
vz_max=220
#kropka czerwona
hc_min=20
hc_max=350
sc_min=110
sc_max=230
vc_min=90
vc_max=170
max_count=100
#segmentation
min_size=35
max_size=2000
#minimalisation
a=7.0
fx=1090
fy=1129
dx=416
dy=207
#control
pic_count=10
max_error=3.9
max_pic=100
"""


def read(tmp_path, text, name="spots.cfg"):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
    return read_legacy_config(path)


def test_thesis_file_gives_the_table_3_defaults(tmp_path):
    got = read(tmp_path, THESIS_FILE)
    det = Detection()
    for colour in ("green", "red"):
        assert HSVBox(**{k: tuple(v) for k, v in got["detection"][colour].items()}) == getattr(det, colour)
    assert {k: got["detection"][k] for k in ("min_size", "max_size", "max_count")} == {
        "min_size": 35,
        "max_size": 2000,
        "max_count": 100,
    }
    assert got["plate"] == {"side": pytest.approx(0.07)}
    assert got["camera"] == {"fx": 1090, "fy": 1129, "cx": 416, "cy": 207}
    assert Capture(**got["capture"]) == Capture()


def test_c_style_numbers_ignore_trailing_text_and_comments_may_be_anything(tmp_path):
    text = "# zażółć gęślą jaźń\r\n\r\n  a = 7.5 cm\r\nmax_error=3.9e0 px # minimisation\r\nfx=+1.09e3\r\n".encode(
        "iso-8859-2", "replace"
    )
    got = read(tmp_path, text)
    assert got == {"plate": {"side": pytest.approx(0.075)}, "capture": {"max_error": 3.9}, "camera": {"fx": 1090.0}}


@pytest.mark.parametrize("lo, hi", [(20, 350), (350, 20)])
def test_legacy_red_hue_is_the_band_through_zero_whichever_way_round(tmp_path, lo, hi):
    assert read(tmp_path, f"hc_min={lo}\nhc_max={hi}\n")["detection"]["red"] == {"h": [350, 20]}


def test_one_end_of_a_box_takes_the_other_from_the_thesis_file(tmp_path):
    got = read(tmp_path, "hz_max=100\nhc_min=10\n")["detection"]
    assert got["green"] == {"h": [70, 100]} and got["red"] == {"h": [350, 10]}
