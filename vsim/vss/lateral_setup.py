"""The lateral response-feedback law built for a run: its gains found or designed.

The runner's lateral-slot factory for ``[lat] law = "feedback"``: the gains come from
the user's or the shipped gains file (:mod:`vsim.vss.gains`) when an entry fits the
run's flight condition, step and sensors, else they are designed at the run's start on
the host's linearization (:mod:`vsim.vss.gain_design`). docs/lateral_vss.md.
"""

from __future__ import annotations

import logging
import time
from typing import Any

from vsim.core.errors import VsimError
from vsim.core.run_meta import DESIGNED_AT_START
from vsim.vss import gain_design
from vsim.vss import gains as cache
from vsim.vss.feedback import ResponseFeedback
from vsim.vss.sensors import SensorSpec

log = logging.getLogger(__name__)


def feedback_law_factory(scenario: Any, host: Any, trim: Any, dt_s: float,
                         host_lin: Any = None, design_lin: Any = None) -> ResponseFeedback:
    """Runner lateral-slot factory: ``[lat] law = "feedback"``.

    Gains per ``lat.gains``: ``cache`` reads models/gains/<aircraft>.toml
    (designing on the host's linearization when the entry is missing),
    ``design`` designs at run start. See docs/lateral_vss.md. ``host_lin`` given
    (the six_dof mode's host with its side-force loop closed,
    :func:`vsim.vss.six_dof_law.side_force_closed`): designed on it, no cache.
    ``design_lin`` given (:func:`vsim.sim.runner.prepare`'s linearization of this host at
    ``trim``): a design at the run's start is made on it, not on the host linearized
    again, which would move prepare's host from its trim (vsim.host.lin_cache).
    """
    lat = scenario.lat
    model = gain_design.target_model(lat.config, target=lat.target or None)
    servos = host.lateral_servos()
    a_lim, r_lim = servos.limit_rad
    spec = SensorSpec() if lat.sensor_noise else SensorSpec().quiet()
    mode = lat.gains
    if mode not in ("cache", "design"):
        raise VsimError(f"{scenario.path}: lat.gains = {mode!r}: allowed cache, design")
    lag = lat.aileron_lag
    miss = (cache.cache_mismatch(scenario.aircraft, lat.config, trim.condition, dt_s, spec, lag)
            if mode == "cache" else "lat.gains = design")
    if host_lin is not None:  # a cached calibration is of the host without side force
        miss = "six_dof: designed with the side-force loop closed"
    gains = cache.load_cached(scenario.aircraft, lat.config) if miss is None else None
    # the calibration's identified modes go with its gains only
    table_i = cache.cached_table_i(scenario.aircraft, lat.config) if gains is not None else None
    read = cache.gains_source(scenario.aircraft, lat.config) if gains is not None else None
    source = (f"{read.path.name} [config.{lat.config}]" if read is not None
              else f"{DESIGNED_AT_START} ({miss})")
    if gains is None:
        t0 = time.perf_counter()
        # matrices: the design reads no python-control system
        lin = (host_lin if host_lin is not None
               else design_lin if design_lin is not None else host.linearize_matrices())
        plant = gain_design.plant_from_linearization(lin, a_lim, r_lim, scenario.aircraft)
        tol = float(lat.design_tolerance_bars)
        gains = gain_design.design_gains(plant, model, spec, tolerance=tol).gains
        log.debug(f"lateral gains {lat.config}: cache miss ({miss}); designed in "
                  f"{time.perf_counter() - t0:.1f} s")
    else:
        log.debug(f"lateral gains {lat.config}: cache hit, {source}")
    law = ResponseFeedback(
        gains,
        model.aileron_max_rad,
        model.rudder_max_rad,
        dt_s,
        aileron_trim_rad=trim.aileron_rad,
        rudder_trim_rad=trim.rudder_rad,
        aileron_limit_rad=a_lim,
        rudder_limit_rad=r_lim,
        sensors=spec,
        seed=scenario.seed,
        aileron_lag=lag,
        target=model,
        servo_tau_s=servos.lag_s,
        input_delay_steps=servos.input_delay_steps,
        servo_rate_limit_rad_s=servos.rate_limit_rad_s,
    )
    law.table_i, law.gains_source = table_i, source
    law.gains_file = read.as_dict() if read is not None else None  # which file, which text
    return law
