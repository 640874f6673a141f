"""ROBOTIS's own Dynamixel SDK (the `dynamixel-sdk` package) against
`gait emulate`: ping, read, sync write, sync read and torque, as a user's
script would. Prints one JSON object of what it saw; the Rust test
(tests/it/sdk.rs) asserts on it.

    python check.py PORT PROTOCOL ID [ID ...]
"""
import json
import sys
import time

from dynamixel_sdk import (COMM_SUCCESS, GroupSyncRead, GroupSyncWrite,
                           PacketHandler, PortHandler)

port_name, protocol, ids = sys.argv[1], float(sys.argv[2]), [int(i) for i in sys.argv[3:]]
v2 = protocol == 2.0
# The control table's addresses: the X-series' (Protocol 2.0) or the AX-12's.
GOAL, PRESENT, TORQUE, WIDTH = (116, 132, 64, 4) if v2 else (30, 36, 24, 2)

port = PortHandler(port_name)
assert port.openPort(), "cannot open " + port_name
assert port.setBaudRate(1000000)
ph = PacketHandler(protocol)
out = {"ping": {}, "present": {}, "goal_read_back": {}, "sync_read": {}, "moved": {}}

def ok(what, comm, err):
    if comm != COMM_SUCCESS or err != 0:
        raise SystemExit("%s: %s %s" % (what, ph.getTxRxResult(comm), ph.getRxPacketError(err)))

def read(id, addr):
    if WIDTH == 4:
        v, comm, err = ph.read4ByteTxRx(port, id, addr)
    else:
        v, comm, err = ph.read2ByteTxRx(port, id, addr)
    ok("read %d@%d" % (id, addr), comm, err)
    return v

for id in ids:
    model, comm, err = ph.ping(port, id)
    ok("ping %d" % id, comm, err)
    out["ping"][id] = model
    out["present"][id] = read(id, PRESENT)

# Goals 100 ticks past the present position, in one sync write.
sw = GroupSyncWrite(port, ph, GOAL, WIDTH)
goals = {id: out["present"][id] + 100 + id for id in ids}
for id, g in goals.items():
    assert sw.addParam(id, list(g.to_bytes(WIDTH, "little")))
comm = sw.txPacket()
assert comm == COMM_SUCCESS, ph.getTxRxResult(comm)
for id in ids:
    out["goal_read_back"][id] = read(id, GOAL)

if v2:
    sr = GroupSyncRead(port, ph, GOAL, WIDTH)
    for id in ids:
        assert sr.addParam(id)
    comm = sr.txRxPacket()
    assert comm == COMM_SUCCESS, ph.getTxRxResult(comm)
    for id in ids:
        assert sr.isAvailable(id, GOAL, WIDTH)
        out["sync_read"][id] = sr.getData(id, GOAL, WIDTH)

# Torque on: the servos turn to their goals (100 ticks at the no-load
# speed take well under the half second given).
for id in ids:
    comm, err = ph.write1ByteTxRx(port, id, TORQUE, 1)
    ok("torque %d" % id, comm, err)
time.sleep(0.5)
for id in ids:
    out["moved"][id] = read(id, PRESENT)
for id in ids:
    comm, err = ph.write1ByteTxRx(port, id, TORQUE, 0)
    ok("torque off %d" % id, comm, err)
port.closePort()
out["goals"] = goals
print(json.dumps(out))
