from crosscheck.interrupts import entry

entry()
