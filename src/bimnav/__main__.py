from bimnav.app.cli import main

raise SystemExit(main())
