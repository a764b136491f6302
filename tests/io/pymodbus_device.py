#!/usr/bin/python3
"""A Modbus TCP device for tests/io/client_test.cc, on pymodbus (Debian python3-pymodbus).

    pymodbus_device.py PORT LOG

Serves known values in every table and encoding (see VALUES in client_test.cc) and appends
every write it gets to LOG, one line each: "<table> <address> <values...>".
"""
import asyncio
import sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartAsyncTcpServer

port, log = int(sys.argv[1]), sys.argv[2]


class Logged(ModbusSequentialDataBlock):
    def __init__(self, name, address, values):
        super().__init__(address, values)
        self.table = name

    def setValues(self, address, values):
        if not isinstance(values, list):
            values = [values]
        with open(log, "a") as f:
            f.write(f"{self.table} {address} {' '.join(str(int(v)) for v in values)}\n")
        super().setValues(address, values)


hr = [0] * 20
hr[0:2] = [0x4148, 0x0000]  # float32 12.5, high word first
hr[2:4] = [0x0000, 0xC050]  # float32 -3.25, low word first
hr[4] = 0xFB2E              # int16 -1234
hr[5] = 6553                # uint16, scale 0.1: 655.3
hr[6:8] = [0xFFFE, 0x7960]  # int32 -100000, high word first
hr[8:10] = [0x5E00, 0xB2D0]  # uint32 3000000000, low word first
hr[14:16] = [0x7FC0, 0x0000]  # float32 NaN
hr[16] = 3                  # uint16 read-write
ir = [0x40E0, 0x0000, 0, 0]  # float32 7.0
store = ModbusSlaveContext(
    di=Logged("di", 0, [1, 0, 0, 0]),
    co=Logged("co", 0, [1, 0, 0, 0]),
    hr=Logged("hr", 0, hr),
    ir=Logged("ir", 0, ir),
    zero_mode=True,
)
context = ModbusServerContext(slaves=store, single=True)
asyncio.run(StartAsyncTcpServer(context=context, address=("127.0.0.1", port)))
