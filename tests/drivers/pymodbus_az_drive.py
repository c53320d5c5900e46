#!/usr/bin/python3
"""An Oriental Motor AZ-style drive (direct data operation) as a Modbus TCP server built with pymodbus:
a peer the project's C++ code did not write, so that the axis driver and the project's own emulator
cannot share a misunderstanding of the register map. Written from the AZ series' Modbus manual:

  0x0058..0x0067  direct data operation, eight 32-bit words (upper word first): operation data No.,
                  method (1 = absolute), position [step], speed [Hz], starting/changing rate,
                  stopping deceleration, operating current, trigger (writing 1 starts the operation)
  0x007C/0x007D   driver input command: bit 4 ZHOME, 5 STOP, 7 ALM-RST (rising edges)
  0x007E/0x007F   driver output status: bit 4 HOME-END, 5 READY, 7 ALM-A, 13 MOVE, 14 IN-POS
  0x0080/0x0081   present alarm code
  0x00CC/0x00CD   feedback position [step]

0x00F0/0x00F1 is a test hook outside the AZ map: writing a code there raises that alarm.

The motor moves at the commanded speed in real time. It stops by itself after --lifetime seconds or
when the process that started it dies.
"""
import argparse
import os
import sys
import threading
import time

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer

DIRECT, METHOD, POSITION, SPEED, TRIGGER = 0x0058, 0x005A, 0x005C, 0x005E, 0x0066
INPUT, OUTPUT, ALARM, FEEDBACK = 0x007C, 0x007E, 0x0080, 0x00CC
TEST_ALARM = 0x00F0
ZHOME, STOP, ALM_RST = 4, 5, 7
HOME_END, READY, ALM_A, MOVE, IN_POS = 4, 5, 7, 13, 14
ALARM_DEVIATION, ALARM_DATA = 0x10, 0x70


def u32(regs, a):
    return (regs[a] << 16) | regs[a + 1]


def s32(v):
    return v - (1 << 32) if v & 0x80000000 else v


class Motor:
    def __init__(self, position, stall_on_move):
        self.lock = threading.Lock()
        self.start, self.goal, self.t0, self.speed = position, position, time.monotonic(), 1.0
        self.homed, self.homing, self.alarm = False, False, 0
        self.moves, self.stall_on_move = 0, stall_on_move
        self.stalled_at = None

    def position(self):
        if self.goal == self.start:
            return self.goal
        travelled = self.speed * (time.monotonic() - self.t0)
        span = abs(self.goal - self.start)
        if self.stalled_at is not None and travelled >= self.stalled_at:
            here = self.start + (self.goal - self.start) * self.stalled_at / span
            self.start = self.goal = round(here)
            self.alarm, self.homed = ALARM_DEVIATION, False
            return self.goal
        if travelled >= span:
            self.start = self.goal
            if self.homing:
                self.homing, self.homed = False, True
            return self.goal
        return round(self.start + (self.goal - self.start) * travelled / span)

    def go(self, goal, speed, stall=False):
        here = self.position()
        self.start, self.goal, self.t0, self.speed = here, goal, time.monotonic(), max(float(speed), 1.0)
        self.stalled_at = abs(goal - here) * 0.4 if stall else None


class Drive(ModbusSequentialDataBlock):
    def __init__(self, motor):
        super().__init__(0, [0] * 0x100)
        self.motor = motor
        self.input = 0

    def getValues(self, address, count=1):
        with self.motor.lock:
            m = self.motor
            pos = m.position()
            moving = pos != m.goal
            out = 0
            if m.homed:
                out |= 1 << HOME_END
            if not m.alarm and not moving:
                out |= 1 << READY
            if m.alarm:
                out |= 1 << ALM_A
            if moving:
                out |= 1 << MOVE
            if not moving and not m.alarm:
                out |= 1 << IN_POS
            for a, v in ((OUTPUT, out), (ALARM, m.alarm), (FEEDBACK, pos & 0xFFFFFFFF)):
                super().setValues(a, [v >> 16, v & 0xFFFF])
        return super().getValues(address, count)

    def setValues(self, address, values):
        super().setValues(address, values)
        regs = self.values
        end = address + len(values)
        with self.motor.lock:
            m = self.motor
            if address <= INPUT + 1 and end > INPUT:
                now = u32(regs, INPUT)
                rising = now & ~self.input
                self.input = now
                if rising & (1 << ALM_RST):
                    m.alarm = 0
                if rising & (1 << STOP):
                    m.go(m.position(), m.speed)
                    m.homing = False
                if rising & (1 << ZHOME) and not m.alarm:
                    m.homing, m.homed = True, False
                    m.go(0, 1000)
            if address <= TEST_ALARM + 1 and end > TEST_ALARM and u32(regs, TEST_ALARM) != 0:
                m.go(m.position(), m.speed)
                m.alarm = u32(regs, TEST_ALARM)
                super().setValues(TEST_ALARM, [0, 0])
            if address <= TRIGGER + 1 and end > TRIGGER and u32(regs, TRIGGER) != 0:
                super().setValues(TRIGGER, [0, 0])
                if m.alarm:
                    return
                if u32(regs, METHOD) != 1 or u32(regs, SPEED) == 0:
                    m.alarm = ALARM_DATA
                    return
                m.moves += 1
                m.go(s32(u32(regs, POSITION)), u32(regs, SPEED), stall=m.moves == m.stall_on_move)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--port", type=int, required=True)
    p.add_argument("--position", type=int, default=500, help="initial position [step]")
    p.add_argument("--stall-on-move", type=int, default=0, help="the Nth move stalls at 40 %% with alarm 0x10")
    p.add_argument("--lifetime", type=float, default=120)
    a = p.parse_args()
    parent = os.getppid()

    def watchdog():
        end = time.monotonic() + a.lifetime
        while time.monotonic() < end and os.getppid() == parent:
            time.sleep(0.1)
        os._exit(0)

    threading.Thread(target=watchdog, daemon=True).start()
    motor = Motor(a.position, a.stall_on_move)
    store = ModbusSlaveContext(hr=Drive(motor), zero_mode=True)
    StartTcpServer(context=ModbusServerContext(slaves=store, single=True), address=("127.0.0.1", a.port))


if __name__ == "__main__":
    sys.exit(main())
