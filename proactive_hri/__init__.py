"""proactive: declarative statecharts over a shared admittance runtime (the `proactive` command).

One import package owns the code and its shipped data, so nothing a user has on sys.path (their
own `runtime/`, `behaviours/` or `specs/` folder) can stand in for any of it. In the repository
its parts are the top-level folders; the wheel installs them beneath this package:

    proactive_hri.statecharts   the spec language            (statecharts/)
    proactive_hri.plant         the tray, partners, the UR   (plant/)
    proactive_hri.runtime       the loop, trials, studies    (runtime/)
    proactive_hri/behaviours    the shipped charts           (behaviours/, data)
    proactive_hri/specs         the shipped configs          (specs/, data)
"""
