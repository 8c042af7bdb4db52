from bimnav.cli import main

raise SystemExit(main())
