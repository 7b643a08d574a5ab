from momas.cli.main import main

raise SystemExit(main())
