"""rmw_dds_common's ``ros_discovery_info`` sample: GUIDs copied into Gids (zero-padded to 24 bytes for
Humble), one node with its readers and writers, the bytes packed by hand from the CDR rules."""

from __future__ import annotations

import numpy as np
import pytest
from cdr_packing import Cdr

from bimnav.ros2 import msgs
from bimnav.ros2.msgs.rmw_dds_common import participant_entities_info


def guids(rng: np.random.Generator, n: int) -> list[bytes]:
    return [rng.bytes(16) for _ in range(n)]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("humble", [False, True])
def test_a_participant_with_one_node_is_its_gid_and_the_node_gids(seed, humble):
    rng = np.random.default_rng(seed)
    participant, (reader,), writers = guids(rng, 1)[0], guids(rng, 1), guids(rng, int(rng.integers(0, 4)))
    info = participant_entities_info(participant, "/robot", "bimnav_twin", [reader], writers, humble=humble)
    assert isinstance(info, msgs.ParticipantEntitiesInfoHumble if humble else msgs.ParticipantEntitiesInfo)
    pad = bytes(8 if humble else 0)
    expected = Cdr().uint8(*participant, *pad).uint32(1).string("/robot").string("bimnav_twin").uint32(1)
    expected.uint8(*reader, *pad).uint32(len(writers))
    for writer in writers:
        expected.uint8(*writer, *pad)
    assert info.serialize() == expected.bytes()
    back = type(info).deserialize(info.serialize())
    assert bytes(back.gid.data) == participant + pad
    assert [bytes(g.data) for g in back.node_entities_info_seq[0].writer_gid_seq] == [w + pad for w in writers]
