"""Writes the edited checkpoints of tests/data/bad/ (each with a sibling `.expect`): the payload
of a saved state with one value edited and the FNV-1a checksum recomputed, so that every edit
passes the checksum and must be caught by the checks after it.

The base state is tests/data/small_channel.toml after 5 steps:

    cargo run --release --example run_scene -- tests/data/small_channel.toml --out /tmp/small --quiet
    python3 tests/data/make_bad_checkpoints.py /tmp/small/checkpoint.ckpt
"""
import json, copy, os, sys
D = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'bad')
base = json.loads(open(sys.argv[1], 'rb').read().decode().split('\n', 1)[1])

def fnv(b):
    h = 0xcbf29ce484222325
    for x in b:
        h ^= x
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h

def write(name, expect, v, raw=None):
    payload = raw if raw is not None else json.dumps(v, separators=(',', ':')).encode()
    with open(os.path.join(D, name + '.ckpt'), 'wb') as f:
        f.write(b'DPD-RBC CHECKPOINT v2 %d %016x\n' % (len(payload), fnv(payload)))
        f.write(payload)
    with open(os.path.join(D, name + '.expect'), 'w') as f:
        f.write('# expect: Checkpoint ' + expect + '\n')

P = lambda v: v['state']['particles']
def index_of(v, pid):
    return P(v)['id'].index(pid)
cell = lambda v: v['state']['cells'][0]
def first_of(v, species):
    beads = set(cell(v)['beads']); cyt = set(cell(v)['cytosol_ids'])
    for k, s in enumerate(P(v)['species']):
        if s == species and P(v)['id'][k] not in beads and P(v)['id'][k] not in cyt:
            return k

edits = []
def edit(name, expect):
    def deco(f):
        edits.append((name, expect, f))
        return f
    return deco

@edit('ckpt_step_at_maximum', 'the next step would overflow')
def _(v): v['state']['step'] = 2**64 - 1; v['state']['steps_taken'] = 5
@edit('ckpt_steps_taken_beyond_step', 'steps taken but the step counter is')
def _(v): v['state']['steps_taken'] = 50
@edit('ckpt_bead_of_another_species', 'not of its membrane')
def _(v): P(v)['species'][index_of(v, cell(v)['beads'][0])] = 0
@edit('ckpt_membrane_particle_not_a_bead', 'but no cell\'s bead')
def _(v): P(v)['species'][first_of(v, 0)] = 2
@edit('ckpt_bead_twice_in_a_ring', 'is also a bead of cell 0')
def _(v): cell(v)['beads'][1] = cell(v)['beads'][0]
@edit('ckpt_bead_missing', 'is not a particle of the state')
def _(v): cell(v)['beads'][0] = 150
@edit('ckpt_cytosol_missing', 'is not a particle of the state')
def _(v): cell(v)['cytosol_ids'][-1] = 200
@edit('ckpt_cytosol_of_another_species', 'not of its cytosol species')
def _(v): P(v)['species'][index_of(v, cell(v)['cytosol_ids'][0])] = 0
@edit('ckpt_cytosol_unsorted', 'not sorted and unique')
def _(v): c = cell(v)['cytosol_ids']; c[0], c[1] = c[1], c[0]
@edit('ckpt_cytosol_dropped', 'cytosol particles saved, the scene places')
def _(v): cell(v)['cytosol_ids'].pop()
@edit('ckpt_cytosol_is_a_bead', 'not of its cytosol species')
def _(v): c = cell(v)['cytosol_ids']; c[0] = cell(v)['beads'][-1]; c.sort()
@edit('ckpt_fluid_relabelled_cytosol', 'species `cytosol`: the scene places 19')
def _(v): P(v)['species'][first_of(v, 0)] = 1
@edit('ckpt_wall_relabelled_fluid', 'lies inside a wall')
def _(v): P(v)['species'][first_of(v, 3)] = 0
@edit('ckpt_fluid_relabelled_wall', 'species `wall`: the scene places 24')
def _(v): P(v)['species'][first_of(v, 0)] = 3
@edit('ckpt_fluid_inside_a_wall', 'lies inside a wall')
def _(v): P(v)['position'][first_of(v, 0)][1] = 0.5
@edit('ckpt_outside_the_periodic_box', 'outside the periodic box')
def _(v): P(v)['position'][first_of(v, 0)][0] = 1e9
@edit('ckpt_id_huge', 'limits.max_particles')
def _(v): P(v)['id'][first_of(v, 0)] = 4294967294
@edit('ckpt_id_beyond_the_scene', 'beyond every id the scene places')
def _(v): P(v)['id'][first_of(v, 0)] = 150
@edit('ckpt_id_twice', 'appears twice')
def _(v): P(v)['id'][1] = P(v)['id'][0]
@edit('ckpt_species_index_out_of_range', 'has species 9 of 4')
def _(v): P(v)['species'][0] = 9
@edit('ckpt_velocity_missing', '96 particle velocities for 97 positions')
def _(v): P(v)['velocity'].pop()
@edit('ckpt_predicted_velocities_missing', 'predicted velocities, expected 97')
def _(v): P(v)['predicted_velocity'] = []
@edit('ckpt_good_state_short', 'the last good state holds')
def _(v): v['state']['good']['id'].pop()
@edit('ckpt_good_state_from_the_future', 'after the state\'s step')
def _(v): v['state']['good']['step'] = 99
@edit('ckpt_good_state_dropped', 'does not match the guard settings')
def _(v): v['state']['good'] = None
@edit('ckpt_membrane_force_short', 'membrane forces saved for a shape of 8')
def _(v): cell(v)['membrane_force'].pop()
@edit('ckpt_cell_added', '2 saved cells for the 1 of the scene')
def _(v): v['state']['cells'].append(copy.deepcopy(cell(v)))
@edit('ckpt_cell_dropped', '0 saved cells for the 1 of the scene')
def _(v): v['state']['cells'] = []
@edit('ckpt_shape_of_1e9_beads', 'saved for a shape of 1000000000')
def _(v): v['scene']['cells'][0]['shape'] = {'paper65': {'beads': 1000000000}}
@edit('ckpt_species_mass_zero', 'species mass')
def _(v): v['scene']['species'][0]['mass'] = 0.0
@edit('ckpt_wall_species_made_mobile', 'must be frozen')
def _(v): v['scene']['species'][3]['mobile'] = True
@edit('ckpt_fluid_made_frozen', 'wall density')
def _(v): v['scene']['species'][0]['mobile'] = False
@edit('ckpt_wall_force_bins_short', 'potential values and')
def _(v):
    f = [x for x in v['forces'] if x[0] == 'near-wall-force'][0]
    f[1][0]['potential'][0].pop()
@edit('ckpt_part_renamed', 'the saved force list')
def _(v): v['forces'][1][0] = 'bogus'
@edit('ckpt_box_of_1e9', 'pair-search grid cells')
def _(v): v['scene']['domain']['size'] = [1e9, 1e9]
@edit('ckpt_membrane_shares_the_fluid_species', 'species of its own')
def _(v): v['scene']['cells'][0]['membrane'] = 0
@edit('ckpt_dt_beyond_friction', 'DPD friction')
def _(v): v['scene']['dt'] = 1.0
@edit('ckpt_null_position', 'payload does not decode')
def _(v): P(v)['position'][0][0] = None

for name, expect, f in edits:
    v = copy.deepcopy(base)
    f(v)
    write(name, expect, v)
# A number beyond f64, written by hand.
raw = json.dumps(base, separators=(',', ':'))
x = json.dumps(P(base)['position'][0][0])
raw = raw.replace('"position":[[' + x, '"position":[[1e999', 1)
assert '1e999' in raw
write('ckpt_number_beyond_f64', 'payload does not decode', None, raw.encode())
print(len(edits) + 1)
