"""Writes the hostile scene files of tests/data/bad/ (each with its `# expect:` line).

Run from anywhere: `python3 tests/data/make_bad_scenes.py`. tests/scene_files.rs
(`bad_input_corpus`) checks every file against its expected error.
"""
import os
D = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'bad')

FLUID = '''[domain]
size = [10.0, 10.0]

[[species]]
name = "plasma"

[[interactions]]
pair = ["plasma", "plasma"]
a = 25.0
gamma = 4.5
'''
FILL = '''
[[fills]]
species = "plasma"
density = 3.0
'''

CHANNEL = '''[domain]
size = [20.0, 12.0]
periodic = [true, false]

[[species]]
name = "plasma"

[[species]]
name = "cytosol"

[[species]]
name = "membrane"

[[species]]
name = "wall"
mobile = false
''' + ''.join(f'''
[[interactions]]
pair = ["{a}", "{b}"]
a = 25.0
gamma = 4.5
''' for a, b in [("plasma","plasma"),("plasma","cytosol"),("plasma","membrane"),("plasma","wall"),
                 ("cytosol","cytosol"),("cytosol","membrane"),("cytosol","wall"),
                 ("membrane","membrane"),("membrane","wall"),("wall","wall")]) + '''
[[fills]]
species = "plasma"
density = 3.0
'''
WALLS = '''
[walls]
species = "wall"
thickness = 1.0
'''
HEX = '[[1.0, 0.0], [0.5, 0.866], [-0.5, 0.866], [-1.0, 0.0], [-0.5, -0.866], [0.5, -0.866]]'
def cell(centroid, shape=HEX, extra=''):
    return f'''
[[cells]]
shape = {shape}
centroid = {centroid}
membrane = "membrane"
{extra}'''

files = {}
def add(name, expect, why, body):
    files[name] = f'# expect: {expect}\n# {why}\n' + body

# --- Sizes: refused before anything is allocated (TooLarge) ---
add('huge_box_with_fill.toml', 'TooLarge pair-search grid cells',
    'A 1e6 x 1e6 box: 10^12 grid cells are refused before the fill is even estimated.',
    FLUID.replace('[10.0, 10.0]', '[1e6, 1e6]') + FILL)
add('large_box_fill.toml', 'TooLarge particles of fill 0',
    'A 5000 x 5000 box (2.5e7 grid cells, within the limit) filled at density 3: 7.5e7 particles.',
    FLUID.replace('[10.0, 10.0]', '[5000.0, 5000.0]') + FILL)
add('dense_fill.toml', 'TooLarge max_particles',
    'Density 1e7 in a 10 x 10 box: 10^9 particles.',
    FLUID + FILL.replace('3.0', '1e7'))
add('dense_fill_region.toml', 'TooLarge particles of fill 1',
    'A second fill, in a 1 x 1 corner, at density 1e9.',
    FLUID + FILL + '''
[[fills]]
species = "plasma"
density = 1e9
min = [0.0, 0.0]
max = [1.0, 1.0]
''')
add('sliver_fill_region.toml', 'TooLarge lattice nodes of fill 0',
    'A 10 x 1e-15 region at density 1e15: 10 particles on a lattice of 3e8 columns.',
    FLUID + '''
[[fills]]
species = "plasma"
density = 1e15
min = [0.0, 5.0]
max = [10.0, 5.000000000000001]
''')
add('fills_add_up.toml', 'TooLarge particles (fills, particles, beads, cytosol and walls)',
    'Six fills of 9e6 particles each: each within the limit, together beyond it.',
    FLUID.replace('[10.0, 10.0]', '[1500.0, 1000.0]') + FILL.replace('3.0', '6.0') * 6)
add('paper65_beads_1e9.toml', 'TooLarge beads of a cell',
    'The paper\'s shape with 10^9 beads.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='{ paper65 = { beads = 1000000000 } }'))
add('deflated_beads_1e7.toml', 'TooLarge max_beads',
    'A deflated shape with 10^7 beads.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='{ deflated = { reduced_area = 0.8, beads = 10000000 } }'))
add('cytosol_density_1e9.toml', 'TooLarge cytosol particles of cell 0',
    'Cytosol at density 1e9 inside a small cell.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='cytosol = { species = "cytosol", density = 1e9 }'))
add('wall_density_1e9.toml', 'TooLarge particles of the lower wall',
    'Wall particles at density 1e9.',
    CHANNEL + WALLS + 'density = 1e9\n')
add('wall_density_from_dense_fill.toml', 'TooLarge particles of fill 0',
    'A dense fluid (1e8) whose density the walls would take too: the fill is refused first.',
    CHANNEL.replace('density = 3.0', 'density = 1e8') + WALLS)
add('substeps_fixed_huge.toml', 'TooLarge membrane sub-steps per step of cell 0',
    '4294967295 membrane sub-steps per step: a run that never ends.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='substeps = 4294967295'))
add('substeps_auto_huge.toml', 'TooLarge max_substeps',
    'A spring modulus of 1e18 kT: the automatic sub-steps would run to 10^8.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='params = { k_spring = 1e18 }'))
add('adaptive_wall_bins_huge.toml', 'TooLarge bins of the adaptive wall force',
    'The adaptive wall force with 10^12 bins.',
    CHANNEL + WALLS + 'adaptive_force = { bins = 1000000000000 }\n')
add('particle_id_huge.toml', 'TooLarge particle ids',
    'An explicit id of 4294967294: the id index would hold 4.3e9 entries (17 GB).',
    FLUID + '''
[[particles]]
species = "plasma"
position = [1.0, 1.0]
velocity = [0.0, 0.0]
id = 4294967294
''')
add('limits_lowered.toml', 'TooLarge the limit 100',
    'The [limits] table lowers max_particles to 100; the fill places 300.',
    FLUID + FILL + '''
[limits]
max_particles = 100
''')
add('limits_beyond_ceiling.toml', 'InvalidParameter limits.max_grid_cells',
    'A limit beyond what the engine can index at all.',
    FLUID + FILL + '''
[limits]
max_grid_cells = 1000000000000
''')
add('limits_unknown_key.toml', 'SceneFile unknown field `max_particle`',
    'A misspelt limit.',
    FLUID + FILL + '''
[limits]
max_particle = 100
''')
add('species_1025.toml', 'TooLarge max_species',
    '1025 species: beyond the default limit of 1024 (the pair table is quadratic).',
    '[domain]\nsize = [10.0, 10.0]\n' + ''.join(f'\n[[species]]\nname = "s{k}"\n' for k in range(1025)))
add('deflation_tiny_decrement.toml', 'TooLarge relaxations of the deflation schedule',
    'A membrane-only scene whose deflation steps by 1e-300: a schedule of 10^299 relaxations.',
    '[deflation]\nn_beads = 80\ndiameter = 6.1\nkt = 1.0\nk_s = 1000.0\nk_a = 6000.0\nk_b = 50.0\ntheta0_rad = 0.0\ntargets = [0.65]\ndecrement = 1e-300\nintermediate_tolerance = 1e-3\nforce_tolerance = 1e-6\nmax_steps_per_stage = 2000000\nperturbation = 1e-3\nseed = 1\n')
add('deflation_endless_stages.toml', 'TooLarge minimiser bead-steps',
    'A deflation allowing 10^18 minimiser steps per relaxation: a run that never ends.',
    files['deflation_tiny_decrement.toml'].split('\n',2)[2].replace('decrement = 1e-300', 'decrement = 0.01').replace('max_steps_per_stage = 2000000', 'max_steps_per_stage = 1000000000000000000'))
add('deflation_beads_1e9.toml', 'TooLarge beads of the deflation protocol',
    'A deflation of a ring of 10^9 beads.',
    files['deflation_tiny_decrement.toml'].split('\n',2)[2].replace('decrement = 1e-300', 'decrement = 0.01').replace('n_beads = 80', 'n_beads = 1000000000'))
add('particles_with_bad_dt.toml', 'InvalidParameter before placement',
    'A list of particles at dt = 1: the friction limit is checked before any particle is placed.',
    FLUID.replace('gamma = 4.5', 'gamma = 45.0') + 'dt = 1.0\n'.join(['']) + ''.join(
        f'\n[[particles]]\nspecies = "plasma"\nposition = [{(k % 10) + 0.5}, {(k // 10) % 10 + 0.5}]\n' for k in range(100)
    ).replace('[[particles]]', '[[particles]]', 1))
# dt must be top-level: prepend
files['particles_with_bad_dt.toml'] = files['particles_with_bad_dt.toml'].replace('[domain]', 'dt = 1.0\n[domain]', 1)

# --- Panics before: typed errors now ---
add('overlapping_cells.toml', 'CellOverlap cells 0 and 1 overlap',
    'Two cells in the same place: the second would delete the first one\'s beads.',
    CHANNEL + WALLS + cell('[8.0, 6.0]') + cell('[8.5, 6.0]'))
add('cell_inside_cell.toml', 'CellOverlap lies inside',
    'A small cell inside a large one.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape=HEX.replace('1.0', '3.0').replace('0.5', '1.5').replace('0.866', '2.598')) + cell('[8.0, 6.0]'))
add('cells_overlap_across_the_box_edge.toml', 'CellOverlap cells 0 and 1',
    'Two cells meeting through the periodic side of the box.',
    CHANNEL + WALLS + cell('[0.5, 6.0]') + cell('[19.7, 6.0]'))
add('duplicated_cell_table.toml', 'CellOverlap cells 0 and 1',
    'The same [[cells]] table twice.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='cytosol = { species = "cytosol", density = 3.0 }') * 2)
add('cell_centroid_nan.toml', 'CellPlacement must be finite',
    'A cell at (nan, 6).',
    CHANNEL + WALLS + cell('[nan, 6.0]'))
add('cell_orientation_inf.toml', 'CellPlacement must be finite',
    'A cell turned by an infinite angle.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='orientation_rad = inf'))
add('cell_far_away.toml', 'CellPlacement outside the box',
    'A cell at x = 1e300 in a periodic box.',
    CHANNEL + WALLS + cell('[1e300, 6.0]'))
add('membrane_species_is_the_fluid.toml', 'CellPlacement species of its own',
    'The membrane species is the fluid\'s: the fluid would never move.',
    CHANNEL.replace('membrane = "membrane"', 'x') + WALLS + cell('[8.0, 6.0]').replace('membrane = "membrane"', 'membrane = "plasma"'))
add('membrane_species_is_the_cytosol.toml', 'CellPlacement species of its own',
    'The membrane species is also the cytosol\'s.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='cytosol = { species = "membrane", density = 3.0 }'))
add('cell_point_nan.toml', 'Membrane non-finite',
    'A bead at (nan, 0).',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape=HEX.replace('[1.0, 0.0]', '[nan, 0.0]')))
add('cell_two_points.toml', 'Membrane at least 3 beads',
    'A ring of two beads.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='[[0.0, 0.0], [1.0, 0.0]]'))
add('cell_clockwise.toml', 'Membrane counterclockwise',
    'A ring running clockwise.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='[[0.5, -0.866], [-0.5, -0.866], [-1.0, 0.0], [-0.5, 0.866], [0.5, 0.866], [1.0, 0.0]]'))
add('cell_bowtie.toml', 'Membrane self-intersecting',
    'A ring crossing itself.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]'))
add('cell_substeps_zero.toml', 'InvalidParameter substeps',
    'Zero sub-steps.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='substeps = 0'))
add('cell_reduced_area_2.toml', 'InvalidParameter reduced_area',
    'A reduced area above 1.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', shape='{ deflated = { reduced_area = 2.0, beads = 80 } }'))
add('cell_rest_length_negative.toml', 'InvalidParameter rest_length',
    'A negative rest length.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='rest_length = -0.2'))
add('cell_cytosol_unknown_species.toml', 'SceneFile unknown species `cytosl`',
    'Cytosol of a species the scene does not have.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='cytosol = { species = "cytosl", density = 3.0 }'))
add('cell_cytosol_density_nan.toml', 'InvalidParameter cytosol density',
    'Cytosol at density nan.',
    CHANNEL + WALLS + cell('[8.0, 6.0]', extra='cytosol = { species = "cytosol", density = nan }'))
add('fill_region_nan.toml', 'InvalidParameter fill region',
    'A fill region with a NaN corner (it would quietly take the box\'s edge).',
    FLUID + FILL + 'min = [nan, 0.0]\n')
add('fill_region_empty.toml', 'InvalidParameter fill region',
    'A fill region outside the box.',
    FLUID + FILL + 'min = [20.0, 20.0]\n')
add('particle_position_nan.toml', 'NonFiniteInput position',
    'A particle at (nan, 1).',
    FLUID + FILL + '\n[[particles]]\nspecies = "plasma"\nposition = [nan, 1.0]\n')
add('particle_velocity_inf.toml', 'NonFiniteInput velocity',
    'A particle moving at infinite speed.',
    FLUID + FILL + '\n[[particles]]\nspecies = "plasma"\nposition = [1.0, 1.0]\nvelocity = [inf, 0.0]\n')
add('particle_inside_wall.toml', 'ParticleOutsideBox inside a wall',
    'A fluid particle placed inside the lower wall.',
    CHANNEL + WALLS + '\n[[particles]]\nspecies = "plasma"\nposition = [1.0, 0.5]\n')
add('particle_id_without_velocity.toml', 'InvalidParameter an explicit id needs a velocity',
    'An explicit id without a velocity.',
    FLUID + FILL + '\n[[particles]]\nspecies = "plasma"\nposition = [1.0, 1.0]\nid = 1000\n')
add('particle_duplicate_id.toml', 'InvalidParameter ids must be unique',
    'Two particles with the id of a filled one.',
    FLUID + FILL + '\n[[particles]]\nspecies = "plasma"\nposition = [1.0, 1.0]\nvelocity = [0.0, 0.0]\nid = 5\n')
add('dt_nan.toml', 'InvalidParameter dt',
    'dt = nan.',
    'dt = nan\n' + FLUID + FILL)
add('dt_too_large.toml', 'InvalidParameter DPD friction',
    'dt far beyond the friction limit (refused before placement).',
    'dt = 0.5\n' + FLUID.replace('gamma = 4.5', 'gamma = 45.0') + FILL.replace('3.0', '6.0'))
add('kt_inf.toml', 'InvalidParameter kT',
    'kT = inf.',
    'kt = inf\n' + FLUID + FILL)
add('cutoff_zero.toml', 'InvalidParameter cutoff',
    'A zero cutoff.',
    'cutoff = 0.0\n' + FLUID + FILL)
add('box_negative.toml', 'InvalidParameter box width',
    'A box of negative width.',
    FLUID.replace('[10.0, 10.0]', '[-10.0, 10.0]') + FILL)
add('box_nan.toml', 'InvalidParameter box height',
    'A box of height nan.',
    FLUID.replace('[10.0, 10.0]', '[10.0, nan]') + FILL)
add('body_force_nan.toml', 'InvalidParameter body force',
    'A NaN body force.',
    FLUID + FILL + '\n[body_force]\nuniform = [nan, 0.0]\n')
add('initial_flow_inverted.toml', 'InvalidParameter initial flow bounds',
    'An initial flow whose bounds are inverted.',
    FLUID + FILL + '\n[initial_flow.poiseuille]\nmean_velocity = 1.0\ny_lower = 9.0\ny_upper = 1.0\n')
add('wall_thickness_below_cutoff.toml', 'InvalidParameter wall thickness',
    'Walls thinner than the cutoff.',
    CHANNEL + WALLS.replace('thickness = 1.0', 'thickness = 0.5'))
add('wall_species_mobile.toml', 'InvalidParameter wall species',
    'Walls of a mobile species.',
    CHANNEL + WALLS.replace('species = "wall"', 'species = "plasma"'))
add('wall_velocity_inf.toml', 'InvalidParameter lower wall velocity',
    'A wall moving at infinite speed.',
    CHANNEL + WALLS + 'lower_velocity = -inf\n')
add('wall_force_gain_2.toml', 'InvalidParameter wall force gain',
    'An adaptive wall force with gain 2.',
    CHANNEL + WALLS + 'adaptive_force = { gain = 2.0 }\n')
add('species_mass_zero.toml', 'InvalidParameter species mass',
    'A species of mass 0.',
    FLUID.replace('name = "plasma"', 'name = "plasma"\nmass = 0.0') + FILL)
add('species_duplicate_name.toml', 'InvalidParameter names must be unique',
    'Two species named plasma.',
    FLUID.replace('[[species]]\nname = "plasma"', '[[species]]\nname = "plasma"\n\n[[species]]\nname = "plasma"') + FILL)
add('guard_max_displacement_negative.toml', 'InvalidParameter max_displacement',
    'A negative displacement limit for the guard.',
    FLUID + FILL + '\n[guard]\nmax_displacement = -1.0\n')
add('deep_nesting.toml', 'SceneFile recursion',
    'Arrays nested 100,000 deep: the parser refuses them without exhausting the stack.',
    'seed = ' + '[' * 100000 + ']' * 100000 + '\n')
add('huge_integer.toml', 'SceneFile',
    'A seed beyond any integer type.',
    'seed = 99999999999999999999999999\n' + FLUID + FILL)
add('negative_seed.toml', 'SceneFile',
    'A negative seed.',
    'seed = -1\n' + FLUID + FILL)
add('species_is_a_table.toml', 'SceneFile',
    'A fill whose species is a table.',
    FLUID + FILL.replace('species = "plasma"', 'species = { name = "plasma" }'))

for name, text in files.items():
    with open(os.path.join(D, name), 'w') as f:
        f.write(text)
print(len(files))
