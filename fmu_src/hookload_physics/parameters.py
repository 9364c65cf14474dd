"""The hook-load model's interface: every parameter, input and output with unit and range.

Defaults are the laboratory rig of the thesis (tables 2, 3 and Appendix A; see
``shared`` laboratory facts): test 1, no circulation, no expansion.
"""
from fmu_base import Variable

P, I, O = "parameter", "input", "output"
# Upper bounds beyond which no string is made or slides, so that a value such as 1e308 is refused
# where the scenario is read instead of overflowing the physics: diamond, the stiffest solid, has a
# Young's modulus of 700-1200 GPa (Callister & Rethwisch, Materials Science and Engineering,
# appendix B); friction coefficients of a string in a hole are 0.1-0.5 in the field (Johancsik,
# Friesen & Dawson 1984, Torque and drag in directional wells) and up to 0.8 on the thesis' rig.
MAX_YOUNGS_MODULUS = 1.2e12   # Pa
MAX_FRICTION = 10.0           # 1
# A drill pipe joint is 8-14 m long (API Spec 5DP ranges 2 and 3, 27-30 ft and 38-45 ft): an
# element's geometry kept over more than 10 m of travel would be that of a neighbour's place.
MAX_GEOMETRY_REFRESH = 10.0   # m

VARIABLES = (
    # drill string
    Variable("pipe_length", "Real", P, "Length of the drill pipe above the BHA", 4.9, "m", above=0.0),
    Variable("pipe_od", "Real", P, "Outer diameter of the drill pipe", 0.010, "m", above=0.0),
    Variable("pipe_id", "Real", P, "Inner diameter of the drill pipe (0 for a solid rod)", 0.0, "m", minimum=0.0),
    Variable("pipe_linear_mass", "Real", P,
             "Mass of the pipe per metre; 0 computes it from steel density, OD and ID", 0.0, "kg/m", minimum=0.0),
    Variable("bha_length", "Real", P, "Length of the bottom-hole assembly", 0.93, "m", above=0.0),
    Variable("bha_od", "Real", P, "Outer diameter of the BHA", 0.049, "m", above=0.0),
    Variable("bha_id", "Real", P, "Inner diameter of the BHA (0 for solid)", 0.0, "m", minimum=0.0),
    Variable("bha_linear_mass", "Real", P,
             "Mass of the BHA per metre; 0 computes it from steel density, OD and ID", 0.0, "kg/m", minimum=0.0),
    Variable("element_count", "Integer", P, "Number N of lumped elements, pipe and BHA together", 10,
             minimum=2, maximum=5000),
    Variable("bha_element_count", "Integer", P, "How many of the N elements make up the BHA", 1, minimum=1),
    Variable("steel_density", "Real", P, "Density of the string's steel", 7850.0, "kg/m3", above=0.0),
    Variable("youngs_modulus", "Real", P, "Young's modulus of the string's steel", 210e9, "Pa", above=0.0,
             maximum=MAX_YOUNGS_MODULUS),
    Variable("string_top_md", "Real", P,
             "Initial measured depth of the string's top (0 = at the annulus exit)", 0.0, "m"),
    # well
    Variable("hole_diameter", "Real", P, "Inner diameter of the annulus outside the listed sections", 0.0545, "m",
             above=0.0),
    Variable("hole_length", "Real", P, "Measured depth of the end of the hole", 5.83, "m", above=0.0),
    Variable("inclination", "Real", P, "Inclination from vertical where no survey is given", 84.0, "deg",
             minimum=0.0, maximum=180.0),
    Variable("survey", "String", P,
             "Well survey rows 'md_m, inclination_deg[, azimuth_deg]' separated by ';' (empty: constant inclination)",
             ""),
    Variable("annulus_sections", "String", P,
             "Annulus sections 'md_top_m, md_bottom_m, diameter_m[, friction_scale[, friction_per_speed_s_per_m]]' "
             "separated by ';'",
             "3.21, 4.12, 0.052"),
    Variable("restrictions", "String", P,
             "Restrictions 'md_m, length_m, static_force_N, kinetic_force_N[, part[, min_od_m]]' separated by ';'; "
             "part is all, pipe, bha, shoulder (the BHA's top face), joints (each element's top face, its "
             "connection, of an element of OD min_od_m or more) or bottom (the lowest element, by the share of its "
             "length inside)", ""),
    # friction
    Variable("mu_static_pipe", "Real", P, "Static friction coefficient of pipe in the hole", 0.4, "1", minimum=0.0,
             maximum=MAX_FRICTION),
    Variable("mu_kinetic_pipe", "Real", P, "Kinetic friction coefficient of pipe in the hole", 0.30, "1",
             minimum=0.0, maximum=MAX_FRICTION),
    Variable("mu_static_bha", "Real", P,
             "Static friction coefficient of the BHA in the hole (the rig shows no first high peak: = kinetic)",
             0.80, "1", minimum=0.0, maximum=MAX_FRICTION),
    Variable("mu_kinetic_bha", "Real", P, "Kinetic friction coefficient of the BHA in the hole", 0.80, "1",
             minimum=0.0, maximum=MAX_FRICTION),
    Variable("mu_static_outside", "Real", P, "Static friction coefficient of elements out of the annulus", 0.4, "1",
             minimum=0.0, maximum=MAX_FRICTION),
    Variable("mu_kinetic_outside", "Real", P, "Kinetic friction coefficient of elements out of the annulus", 0.2,
             "1", minimum=0.0, maximum=MAX_FRICTION),
    Variable("friction_noise_amplitude", "Real", P,
             "Half-width of a uniform random fluctuation added to in-hole friction coefficients", 0.0, "1",
             minimum=0.0),
    Variable("friction_noise_interval", "Real", P,
             "Time between new draws of the friction fluctuation while friction_noise_length is 0 (at least "
             "max_internal_step)", 0.01, "s",
             above=0.0),
    Variable("friction_noise_length", "Real", P,
             "0: the fluctuation is drawn anew in time (friction_noise_interval); > 0: it belongs to the wall, "
             "a draw per length of hole that an element's centre lies in (a rough wall)", 0.0, "m", minimum=0.0),
    Variable("seed", "Integer", P, "Seed of the friction fluctuation", 1, minimum=0),
    # mud
    Variable("annulus_filled", "Boolean", P, "Whether mud fills the annulus (buoyancy, drag, flow forces)", False),
    Variable("mud_density", "Real", P, "Mud density", 1000.0, "kg/m3", minimum=0.0),
    Variable("mud_viscosity", "Real", P, "Mud dynamic viscosity", 0.001, "Pa.s", above=0.0),
    Variable("annulus_eccentricity", "Real", P,
             "Offset of the string's axis from the hole's over the radial clearance (0 concentric, 1 lying on "
             "the wall); lowers the gap flow's pressure drop (laminar 1/(1 + 1.5 e^2), turbulent "
             "Haciislamoglu & Cartalos 1994)", 0.0, "1", minimum=0.0, maximum=1.0),
    Variable("drag_model", "Integer", P,
             "Mud drag on the string's surface: 1 thesis eq. 9 (Couette estimate); 2 wall shear of the gap "
             "flow, f rho u^2/8 (signed) with the pressure drop's Darcy friction factor", 1, minimum=1, maximum=2),
    # top spring and hoisting
    Variable("top_spring_enabled", "Boolean", P,
             "Whether a tension-only spring joins hook and string (the rig's); else the pipe joins them", True),
    Variable("top_spring_stiffness", "Real", P, "Stiffness of the top spring", 2730.0, "N/m", above=0.0),
    Variable("top_spring_damping", "Real", P,
             "Viscous damping in parallel with the top spring while it is taut (Kelvin-Voigt)", 0.0, "N.s/m",
             minimum=0.0),
    Variable("top_spring_free_length", "Real", P, "Free length of the top spring", 0.20, "m", minimum=0.0),
    Variable("initial_top_spring_stretch", "Real", P,
             "Stretch of the top spring at t = 0 (negative: slack wire) unless initial_equilibrium", 0.0, "m"),
    Variable("initial_equilibrium", "Boolean", P,
             "Start from the friction-free static equilibrium of the string hanging on the hook", False),
    Variable("number_of_lines", "Integer", P, "Lines strung between crown and travelling block", 1, minimum=1,
             maximum=20),
    Variable("sheave_efficiency", "Real", P, "Tension ratio across one sheave", 1.0, "1", above=0.0, maximum=1.0),
    Variable("hook_load_sensor", "Integer", P,
             "Line whose tension the hook-load reading is n times: 1 the deadline (thesis eq. 1); 2 the fast "
             "line (reads high while hoisting, low while lowering)", 1, minimum=1, maximum=2),
    Variable("block_mass", "Real", P, "Mass of travelling block and hook", 0.0, "kg", minimum=0.0),
    Variable("gravity", "Real", P, "Gravitational acceleration", 9.81, "m/s2", above=0.0),
    Variable("block_drive", "Integer", P,
             "1: integrate block_velocity; 2: follow block_position (extrapolated with block_velocity)", 1,
             minimum=1, maximum=2),
    Variable("max_internal_step", "Real", P,
             "Largest internal integration step (at least 1 us: the cost of a step grows as its inverse)", 1e-3,
             "s", minimum=1e-6),
    Variable("theta", "Real", P, "Implicitness of the theta time-stepping scheme (0.5 to 1)", 0.6, "1",
             minimum=0.5, maximum=1.0),
    Variable("geometry_refresh_distance", "Real", P,
             "How far an element moves before the time steps evaluate its direction and curvature in the well "
             "again: its geometry is that of the cell of this length its top lies in (0: evaluated at its place "
             "every step it has moved, exact; at most 10 m, under a joint's length)", 0.0, "m",
             minimum=0.0, maximum=MAX_GEOMETRY_REFRESH),
    # inputs
    Variable("block_velocity", "Real", I, "Upward velocity of the travelling block (hook)", 0.0, "m/s"),
    Variable("block_position", "Real", I, "Travel of the block from its start, upward", 0.0, "m"),
    Variable("block_acceleration", "Real", I, "Upward acceleration of the block (block inertia)", 0.0, "m/s2"),
    Variable("pump_flow_rate", "Real", I, "Mud flow rate pumped through the annulus toward the exit", 0.0, "m3/s"),
    # outputs
    Variable("hook_load", "Real", O,
             "Hook load as the rig reads it, n times the sensed line's tension (thesis eq. 1: n F_dl)", unit="N"),
    Variable("deadline_tension", "Real", O, "Tension in the deadline", unit="N"),
    Variable("string_top_force", "Real", O, "Tension between hook and string top (rig: the force sensor)",
             unit="N"),
    Variable("hook_position", "Real", O, "Travel of the hook used by the model", unit="m"),
    Variable("string_travel", "Real", O, "Distance the string top has moved toward the exit (rig's reel)",
             unit="m"),
    Variable("string_top_velocity", "Real", O, "Velocity of the string's top element toward the exit",
             unit="m/s"),
    Variable("bit_depth", "Real", O, "Measured depth of the bottom of the string", unit="m"),
    Variable("bit_velocity", "Real", O, "Velocity of the bottom element toward the exit", unit="m/s"),
    Variable("top_spring_stretch", "Real", O, "Stretch of the top spring beyond its free length (0 when slack)",
             unit="m"),
    Variable("top_spring_length", "Real", O, "Length of the top spring (its free length while slack)", unit="m"),
    Variable("friction_force", "Real", O,
             "Total friction (Coulomb, with its viscous part) and restriction force, positive down-hole", unit="N"),
    Variable("fluid_drag_force", "Real", O,
             "Total drag of the mud on the string's surface (eq. 9 or wall shear, drag_model), positive down-hole",
             unit="N"),
    Variable("flow_pressure_force", "Real", O,
             "Total pressure force of annular flow on the string's cross-sections, positive down-hole", unit="N"),
    Variable("weight_component", "Real", O, "Buoyed weight along the hole axis, positive down-hole", unit="N"),
    Variable("stuck_element_count", "Integer", O, "Number of elements at rest (held by static friction)"),
    Variable("string_stuck", "Boolean", O, "True while every element is at rest"),
)

DEFAULTS = {v.name: v.start for v in VARIABLES if v.causality == P}
