from hydrofold.cli import main

raise SystemExit(main())
