from safeplan.cli import main

raise SystemExit(main())
