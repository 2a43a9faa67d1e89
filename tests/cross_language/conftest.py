import signal

# A test run started in the background inherits SIGINT ignored (a shell does that for `cmd &`), and
# the tools rightly keep an inherited ignore; the signal tests stand for a terminal's Ctrl-C, so the
# tools they start get SIGINT as a terminal gives it.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
