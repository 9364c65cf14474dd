"""The hook-load model's set-up in C (model.c, well.c): the parameters' cross checks and the
parsing of the table parameters refuse bad input with the messages the project has always
given (naming the parameter, the row and what is accepted), and the string's discretisation
follows its formulas."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_base import ParameterError
from hookload_physics import HookLoadModel
from hookload_physics.drill_string import DrillString, Section

REFUSED = [
    ({'mu_static_pipe': 0.1},
     "parameter 'mu_static_pipe' = 0.1: accepted >= mu_kinetic_pipe = 0.3 (static friction is not below "
     'kinetic, thesis eq. 10)'),
    ({'mu_kinetic_bha': 0.9},
     "parameter 'mu_static_bha' = 0.8: accepted >= mu_kinetic_bha = 0.9 (static friction is not below "
     'kinetic, thesis eq. 10)'),
    ({'mu_static_outside': 0.1},
     "parameter 'mu_static_outside' = 0.1: accepted >= mu_kinetic_outside = 0.2 (static friction is not "
     'below kinetic, thesis eq. 10)'),
    ({'friction_noise_amplitude': 0.1, 'friction_noise_interval': 0.0001},
     "parameter 'friction_noise_interval' = 0.0001 s: accepted >= max_internal_step = 0.001 s (at most "
     'one new draw per internal step)'),
    ({'bha_element_count': 10},
     "parameter 'bha_element_count' = 10: accepted 1 to element_count - 1 = 9"),
    ({'pipe_id': 0.02},
     "parameter 'pipe_id' = 0.02 m: accepted [0, pipe_od = 0.01) m"),
    ({'bha_id': 0.049},
     "parameter 'bha_id' = 0.049 m: accepted [0, bha_od = 0.049) m"),
    ({'survey': '0,80;0,81'},
     "parameter 'survey': measured depths must increase strictly from row to row"),
    ({'survey': '0,190'},
     "parameter 'survey': inclination_deg accepted in [0, 180] deg"),
    ({'survey': '0,abc'},
     "parameter 'survey', row 1: inclination_deg = 'abc' is not a finite number; rows are: md_m, "
     'inclination_deg, azimuth_deg [0.0]'),
    ({'survey': '0'},
     "parameter 'survey', row 1 ('0'): expected 2 to 3 comma-separated values: md_m, inclination_deg, "
     'azimuth_deg [0.0]'),
    ({'survey': '1,2,3,4'},
     "parameter 'survey', row 1 ('1,2,3,4'): expected 2 to 3 comma-separated values: md_m, "
     'inclination_deg, azimuth_deg [0.0]'),
    ({'survey': '0x10,5'},
     "parameter 'survey', row 1: md_m = '0x10' is not a finite number; rows are: md_m, inclination_deg, "
     'azimuth_deg [0.0]'),
    ({'survey': '1e,5'},
     "parameter 'survey', row 1: md_m = '1e' is not a finite number; rows are: md_m, inclination_deg, "
     'azimuth_deg [0.0]'),
    ({'survey': '1__0,5'},
     "parameter 'survey', row 1: md_m = '1__0' is not a finite number; rows are: md_m, inclination_deg, "
     'azimuth_deg [0.0]'),
    ({'annulus_sections': '3,2,0.05'},
     "parameter 'annulus_sections', section 1: need 0 <= md_top < md_bottom <= hole_length = 5.83 m, got "
     '3 to 2 m'),
    ({'annulus_sections': '1,2,0.05;1.5,3,0.05'},
     "parameter 'annulus_sections', section 2 overlaps the one before it"),
    ({'annulus_sections': '1,2,0.005'},
     "parameter 'annulus_sections': the narrowest hole diameter 0.005 m must exceed the string's largest "
     'OD 0.049 m (bha_od / pipe_od)'),
    ({'annulus_sections': '1,2,-1'},
     "parameter 'annulus_sections', section 1: diameter_m accepted > 0 m, friction_scale >= 0"),
    ({'annulus_sections': '1, 2, 0.06; 3, 4, 0.06, 1.0, -0.3'},
     "parameter 'annulus_sections', section 2: friction_per_speed_s_per_m = -0.3 s/m: accepted >= 0 s/m"),
    ({'annulus_sections': '1, 2, 0.06, 1.0, x'},
     "parameter 'annulus_sections', row 1: friction_per_speed_s_per_m = 'x' is not a finite number; rows are: "
     'md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'annulus_sections': '1,2,inf'},
     "parameter 'annulus_sections', row 1: diameter_m = 'inf' is not a finite number; rows are: "
     'md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'annulus_sections': '  ;; 1,2,0.06 ; 2, 3 , nan'},
     "parameter 'annulus_sections', row 2: diameter_m = 'nan' is not a finite number; rows are: "
     'md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'annulus_sections': '1, 2, 0.06, 1, 0.3, 5'},
     "parameter 'annulus_sections', row 1 ('1, 2, 0.06, 1, 0.3, 5'): expected 3 to 5 comma-separated values: "
     'md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'annulus_sections': "1, 2, 'x'"},
     'parameter \'annulus_sections\', row 1: diameter_m = "\'x\'" is not a finite number; rows are: '
     'md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'annulus_sections': '1, 2, "it\'s"'},
     'parameter \'annulus_sections\', row 1: diameter_m = \'"it\\\'s"\' is not a finite number; rows '
     'are: md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]'),
    ({'restrictions': '1,0,1,1'},
     "parameter 'restrictions', row 1: accepted length_m > 0, 0 <= kinetic_force_N <= static_force_N, min_od_m >= 0"),
    ({'restrictions': '1,1,1,1,top'},
     "parameter 'restrictions', row 1: part = 'top'; accepted: all, pipe, bha, shoulder, joints, bottom"),
    ({'restrictions': '1,1,1,2'},
     "parameter 'restrictions', row 1: accepted length_m > 0, 0 <= kinetic_force_N <= static_force_N, min_od_m >= 0"),
    ({'restrictions': "1,1,1,1,'x'"},
     'parameter \'restrictions\', row 1: part = "\'x\'"; accepted: all, pipe, bha, shoulder, joints, bottom'),
    ({'restrictions': '100%s, %n'},
     "parameter 'restrictions', row 1 ('100%s, %n'): expected 4 to 6 comma-separated values: md_m, "
     'length_m, static_force_N, kinetic_force_N, part [all], min_od_m [0.0]'),
    ({'restrictions': '1,1,1,1,joints,-0.1'},
     "parameter 'restrictions', row 1: accepted length_m > 0, 0 <= kinetic_force_N <= static_force_N, min_od_m >= 0"),
    ({'restrictions': '1,1,1,1,Pipe'},
     "parameter 'restrictions', row 1: part = 'Pipe'; accepted: all, pipe, bha, shoulder, joints, bottom"),
    ({'hole_length': 5.0, 'annulus_sections': ''},
     "parameter 'hole_length' = 5 m: must be >= the initial bit depth string_top_md + pipe_length + "
     'bha_length = 5.83 m'),
    ({'hole_diameter': 0.04},
     "parameter 'hole_diameter': the narrowest hole diameter 0.04 m must exceed the string's largest OD "
     '0.049 m (bha_od / pipe_od)'),
]


@pytest.mark.parametrize("parameters, message", REFUSED)
def test_bad_parameters_are_refused_with_their_message(parameters, message):
    with pytest.raises(ParameterError) as refused:
        HookLoadModel(parameters)
    assert str(refused.value) == message


def test_unknown_parameters_are_named():
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) \['nope', 'other'\]; accepted: \['annulus"):
        HookLoadModel({"nope": 1, "other": 2})


def test_tables_with_white_space_empty_rows_and_optional_columns_are_read():
    model = HookLoadModel({"survey": " 0, 80 ;; 3, 84, 10; 6.5 , 88, 350 ; ",
                           "annulus_sections": "4.5, 5, 0.06; 1, 2, 0.052, 1.5",
                           "restrictions": "3.3, 0.05, 1.5, 1.0, shoulder; 1, 1_0e-1, 2, 1"})
    loads = model.element_loads(np.zeros(10), np.zeros(10))
    assert math.radians(80.0) < loads.inclination[0] < loads.inclination[-1] < math.radians(88.0)
    tidy = {"survey": "0,80;3,84,10;6.5,88,350", "annulus_sections": "4.5,5,0.06,1;1,2,0.052,1.5",
            "restrictions": "3.3,0.05,1.5,1,shoulder;1,1.0,2,1,all"}   # 1_0e-1 is 10e-1
    same = HookLoadModel(tidy).element_loads(np.zeros(10), np.zeros(10))
    for name in ("inclination", "mu_static", "mu_kinetic", "restriction_static", "restriction_kinetic"):
        assert np.array_equal(getattr(loads, name), getattr(same, name)), name
    unscaled = HookLoadModel({**tidy, "annulus_sections": "4.5,5,0.06,1;1,2,0.052,1"})
    assert not np.array_equal(unscaled.element_loads(np.zeros(10), np.zeros(10)).mu_kinetic, loads.mu_kinetic)
    assert loads.restriction_static.sum() == pytest.approx(2.0) and loads.restriction_kinetic.sum() == pytest.approx(1.0)


def test_sections_are_split_into_elements_joined_by_half_elements_in_series():
    steel, youngs = 7850.0, 2.1e11
    string = DrillString.from_sections([Section(900.0, 0.127, 0.108, 29.0, 3, False),
                                        Section(120.0, 0.165, 0.07, 0.0, 2, True)],
                                       steel_density=steel, youngs_modulus=youngs, string_top_md=10.0)
    area = np.array([math.pi / 4 * (0.127 ** 2 - 0.108 ** 2)] * 3 + [math.pi / 4 * (0.165 ** 2 - 0.07 ** 2)] * 2)
    length = np.array([300.0] * 3 + [60.0] * 2)
    assert string.length.tolist() == length.tolist()
    assert string.top0.tolist() == [10.0, 310.0, 610.0, 910.0, 970.0]
    assert string.mass == pytest.approx(length * np.array([29.0] * 3 + [steel * area[3]] * 2), rel=1e-15)
    assert string.axial_stiffness == pytest.approx(youngs * area, rel=1e-15)
    compliance = length / (2.0 * youngs * area)
    assert string.spring_stiffness == pytest.approx(1.0 / (compliance[:-1] + compliance[1:]), rel=1e-15)
    assert string.is_bha.tolist() == [False, False, False, True, True] and string.shoulder_element == 3
    model = HookLoadModel({"hole_length": 1100.0, "hole_diameter": 0.25, "annulus_sections": ""}, string)
    assert model.string.mass.tolist() == string.mass.tolist() and model.string.count == 5


def test_tables_as_rows_make_the_model_their_text_makes():
    text = {"survey": "0, 80; 3, 84, 10; 6.5, 88, 350", "annulus_sections": "4.5, 5, 0.06; 1, 2, 0.052, 1.5"}
    full = {"survey": [[0.0, 80.0, 0.0], [3.0, 84.0, 10.0], [6.5, 88.0, 350.0]],
            "annulus_sections": np.array([[4.5, 5.0, 0.06, 1.0, 0.0], [1.0, 2.0, 0.052, 1.5, 0.0]])}
    short = {"survey": "0, 80; 3, 84; 6.5, 88", "annulus_sections": "4.5, 5, 0.06; 1, 2, 0.052"}
    short_rows = {"survey": [[0.0, 80.0], [3.0, 84.0], [6.5, 88.0]],
                  "annulus_sections": [[4.5, 5.0, 0.06], [1.0, 2.0, 0.052]]}
    moved = {**full, "annulus_sections": full["annulus_sections"] * [1.0, 1.0, 1.0, 1.1, 1.0]}

    def loads(parameters):
        model = HookLoadModel(parameters)
        found = model.element_loads(np.full(10, 0.3), np.zeros(10))
        return np.concatenate([found.inclination, found.azimuth_change, found.mu_kinetic, found.drag,
                               model.annulus_top, model.annulus_bottom, model.annulus_friction_scale])

    assert np.array_equal(loads(full), loads(text))
    assert np.array_equal(loads(short_rows), loads(short))
    assert not np.array_equal(loads(short), loads(text)) and not np.array_equal(loads(moved), loads(text))


@pytest.mark.parametrize("parameters, message", [
    ({"survey": [[0.0, 80.0], [3.0, math.nan]]},
     "parameter 'survey', row 2: inclination_deg = nan is not a finite number; rows are: md_m, inclination_deg, "
     "azimuth_deg [0.0]"),
    ({"survey": [[0.0]]},
     "parameter 'survey': rows of 2 to 3 numbers accepted (md_m, inclination_deg, azimuth_deg [0.0]), got an array "
     "of shape (1, 1)"),
    ({"survey": [[0.0, 80.0], [3.0]]},
     "parameter 'survey': accepted a text or rows of numbers: md_m, inclination_deg, azimuth_deg [0.0]"),
    ({"survey": [[3.0, 80.0], [3.0, 81.0]]},
     "parameter 'survey': measured depths must increase strictly from row to row"),
    ({"annulus_sections": [[1.0, 2.0, 0.052, 1.0, 0.0, 7.0]]},
     "parameter 'annulus_sections': rows of 3 to 5 numbers accepted (md_top_m, md_bottom_m, diameter_m, "
     "friction_scale [1.0], friction_per_speed_s_per_m [0.0]), got an array of shape (1, 6)"),
    ({"annulus_sections": [[1.0, 2.0, math.inf]]},
     "parameter 'annulus_sections', row 1: diameter_m = inf is not a finite number; rows are: md_top_m, "
     "md_bottom_m, diameter_m, friction_scale [1.0], friction_per_speed_s_per_m [0.0]"),
    ({"annulus_sections": [[2.0, 1.0, 0.052]]},
     "parameter 'annulus_sections', section 1: need 0 <= md_top < md_bottom <= hole_length = 5.83 m, got 2 to 1 m"),
])
def test_bad_table_rows_are_refused_with_their_message(parameters, message):
    with pytest.raises(ParameterError) as refused:
        HookLoadModel(parameters)
    assert str(refused.value) == message
