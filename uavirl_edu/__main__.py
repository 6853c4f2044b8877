from ._internal.atomic_files import interrupt_once
from .cli.main import main

interrupt_once()  # the command line's process: a second Ctrl-C does not break the clean exit
raise SystemExit(main())
