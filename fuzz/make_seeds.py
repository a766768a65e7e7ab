"""Writes the hand-made seed inputs of fuzz/corpus/fmi2_calls, in the byte
encoding of tests/fmi2_driver/mod.rs (one byte per choice, see Driver::step).
Rerun after changing the encoding: python3 fuzz/make_seeds.py"""
import pathlib

OUT = pathlib.Path(__file__).resolve().parent / "corpus" / "fmi2_calls"
SLOT0, SLOT1 = 2, 1          # component choice bytes (k % 2)
INSTANTIATE, ENTER, EXIT, TERMINATE, RESET = 0, 4, 5, 6, 7
GET_REAL, SET_REAL, GET_STATE, SET_STATE, SERIALIZE, DESERIALIZE, DO_STEP = 8, 12, 16, 17, 20, 21, 25


def step(slot=SLOT0, h_index=1):
    # comp, t = own time, h from the table (1e-3, 0.01, 0.02, 0.05, 3e-3), noSetFMUStatePrior
    return [DO_STEP, slot, 5, 3, h_index, 0]


def set_real(real_index, typical, variation, slot=SLOT0):
    # comp, one vr of type Real (index among the Reals), a typical value with a variation, non-NULL arrays
    return [SET_REAL, slot, 2, 2, real_index, 4, typical, variation, 1, 1]


def get_real(real_index, slot=SLOT0):
    return [GET_REAL, slot, 2, 2, real_index, 2]


seeds = {
    "steps": [2, 0] + sum((step() for _ in range(30)), []),
    "tunable_between_steps": [2, 1] + step() + set_real(26, 0, 0) + get_real(26) + step() + get_real(5) + get_real(11),
    "fixed_before_init": [1, 0] + set_real(51, 0, 5) + set_real(44, 0, 1) + [ENTER, SLOT0, EXIT, SLOT0] + step() + get_real(22)
    + [TERMINATE, SLOT0, RESET, SLOT0],
    "state_to_other_instance": [3, 0, 0] + step() + [GET_STATE, SLOT0, 0, SERIALIZE, SLOT0, 0, 2, 1,
                                                     DESERIALIZE, SLOT1, 1, 2, 1, 1, SET_STATE, SLOT1, 1] + step(SLOT1) + get_real(5, SLOT1),
    "bad_instantiate": [0, INSTANTIATE, 0, 3, 0, 0, 0, 0, INSTANTIATE, 1, 0, 3, 3, 0, 1, INSTANTIATE, 0, 0, 0, 4, 2, 1],
    "garbage_state": [2, 0, DESERIALIZE, SLOT0, 0, 20] + list(b'{"model":"TetheredAerostat","guid"') + [2, 0, 1, SET_STATE, SLOT0, 0],
    "empty": [],
}
OUT.mkdir(parents=True, exist_ok=True)
for name, data in seeds.items():
    (OUT / name).write_bytes(bytes(data))
print(f"{len(seeds)} seeds in {OUT}")
