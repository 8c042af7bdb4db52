"""The operator API by concern, one router each; :func:`bimnav.app.server.api.create_app` mounts them."""

from bimnav.app.server.routers import (
    beacons,
    findings,
    live,
    localization,
    mission,
    model3d,
    robots,
    site,
    storey,
    study,
    survey,
    survey_plans,
    viewing,
)

ROUTERS = (viewing.router, mission.router, site.router, localization.router, beacons.router, storey.router,
           study.router, live.router, findings.router, survey.router, survey_plans.router,
           model3d.router, robots.router)
