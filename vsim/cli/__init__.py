"""One module per ``vsim`` subcommand (see :mod:`vsim.cli.main`)."""
