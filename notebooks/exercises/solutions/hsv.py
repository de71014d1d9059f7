"""Exercise 1: the thesis's boxes (Table 3) with the value bands moved down to the dim light."""

from spotcal.session.model import Detection, HSVBox

# The dots now measure V ≈ 60 (the green box wanted 80..220, the red 90..170). The bright red robot
# part (V ≈ 200) must stay out, so the upper V bound comes down too. Lowering V lets the dim bluish
# belt (S ≈ 60) into the green box, in fragments of dot size: the green S floor goes up to 100.
DIM_LIGHT = Detection(green=HSVBox((70, 112), (100, 210), (35, 120)), red=HSVBox((350, 20), (110, 230), (35, 120)))
