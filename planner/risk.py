"""Risk of rolling contact fatigue per curve and rail, from a surrogate model.

For every row of a validated network (one curve and rail) and every vehicle
type of its traffic mix, the surrogate answers for that vehicle alone: crack
depth growth and natural wear in mm/MGT, the damage index per axle passage,
FI_surf, T-gamma.  Rates per MGT add up over the mix in proportion to the
tonnage shares (each vehicle's rate already counts its own axle passages per
MGT, ``1e6 / axle load in t``); the damage index per MGT is the share-weighted
sum of ``di_per_axle * 1e6 / axle_t``.  Standard deviations of independent
vehicle contributions add in quadrature.

The **magic wear rate** is the crack growth rate; the artificial removal it
calls for is ``max(0, crack growth - natural wear)``.  A negative damage
index per MGT (natural wear removes the fatigue damage faster than the
traffic adds it) is reported as ``wear_dominated`` with ``di_per_MGT`` 0; the
signed value is ``di_net_per_MGT``.

Curves are ranked in the order a planner acts on them (:func:`risk_order`):

1. those that need artificial removal (``grinding_needed``: natural wear does
   not keep up with crack growth, or the crack is at or past the crack limit
   :data:`CRACK_LIMIT_MM` already) before those that do not;
2. then by the time until the crack reaches the limit at the net rate
   ``crack growth - natural wear`` (``years_to_crack_limit``, 0 for a crack
   at the limit, infinite where wear keeps up), shortest first;
3. then by the conservative magic wear rate per year, the crack growth at a
   one-sided 95 % bound, ``(crack growth + z sd) * MGT/year`` (``z = 1.645``,
   ``risk_mm_per_year``), largest first, so an uncertain answer ranks above
   a confident one with the same mean;
4. ties by the artificial removal needed and the net damage index
   (largest first), then rail and curve id.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd

from highfi.constants import GRAVITY_M_PER_S2
from highfi.damage import DamageParameters, crack_surface_length_mm, severity_category
from highfi.inputs import INPUTS
from highfi.vehicle import preset
from planner.decisions import RAIL_PREFIXES
from planner.network import SIMULATOR_INPUTS
from planner.traffic import traffic_mix

__all__ = ["vehicle_queries", "curve_risk", "risk_columns", "risk_order", "SPEED_CAP_KMH",
           "RAIL_FRICTION", "RISK_Z", "CRACK_LIMIT_MM"]

#: Vehicles do not all run at line speed: freight and heavy haul are capped [km/h].
SPEED_CAP_KMH = {"passenger": math.inf, "commuter": math.inf, "freight": 100.0,
                 "heavy_haul": 80.0}
#: Rail-top friction coefficient assumed for each lubrication state: the
#: simulator's default (dry rail) where the top stays dry, as it does under
#: gauge-face greasing.
RAIL_FRICTION = {"dry": INPUTS["friction"].default, "wet": 0.25,
                 "greased": INPUTS["friction"].default}
#: One-sided 95 % normal quantile used for the conservative ranking.
RISK_Z = 1.645
#: Cracks deeper than this are out of the shallow regime [mm]: the crack limit
#: the ranking counts the time to (the plan's default preventive limit).
CRACK_LIMIT_MM = 0.5

#: The simulator's default damage parameters (the crack angle of the severity in a year).
_DAMAGE = DamageParameters()

_PER_VEHICLE = ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT", "di_per_axle", "fi_surf",
                "tgamma_N")


def vehicle_queries(network: pd.DataFrame) -> pd.DataFrame:
    """Surrogate inputs for every (network row, vehicle of its mix).

    Parameters
    ----------
    network : DataFrame
        Validated network (:func:`planner.network.load_network`).

    Returns
    -------
    DataFrame
        ``row`` (the network row's position), ``vehicle``, ``share`` and the
        simulator's inputs: ``axle_load_kN``, ``radius_m``, ``speed_kmh``,
        ``kx_MN_per_m``, ``ky_MN_per_m`` (the preset's), ``cant_mm``,
        ``friction``, ``hardness_HB``, ``rail_wear_mm``, ``lubrication``.
    """
    return pd.DataFrame(_query_columns(network))


def _query_columns(network) -> dict[str, np.ndarray]:
    """:func:`vehicle_queries` as NumPy arrays; ``network`` a DataFrame or a mapping
    of column name to array (:func:`planner.network.validate_records`)."""
    mixes = traffic_mix(network)
    counts = np.fromiter(map(len, mixes), dtype=np.intp, count=len(mixes))
    rows = np.repeat(np.arange(len(mixes)), counts)
    vehicles = np.array([vehicle for mix in mixes for vehicle, _ in mix], dtype=object)
    shares = np.fromiter((share for mix in mixes for _, share in mix), dtype=float,
                         count=len(rows))
    names = sorted(set(vehicles))
    lookup = {name: code for code, name in enumerate(names)}
    code = np.fromiter(map(lookup.__getitem__, vehicles), dtype=np.intp, count=len(vehicles))
    presets = [preset(name) for name in names]

    def per_vehicle(values):
        return np.asarray(values, dtype=float)[code]

    # The network's columns under the simulator's names (planner.network.SIMULATOR_INPUTS).
    row_inputs = {name: np.asarray(network[column])[rows]
                  for column, name in SIMULATOR_INPUTS.items()}
    lubrication = row_inputs["lubrication"]
    friction = [RAIL_FRICTION.get(state) for state in lubrication]
    if None in friction:
        raise ValueError(f"unknown lubrication {lubrication[friction.index(None)]!r}; "
                         f"allowed: {', '.join(RAIL_FRICTION)}")
    return {
        "row": rows, "vehicle": vehicles, "share": shares,
        "axle_load_kN": per_vehicle([v.axle_load_N / 1e3 for v in presets]),
        "radius_m": row_inputs["radius_m"].astype(float),
        "speed_kmh": np.minimum(row_inputs["speed_kmh"].astype(float),
                                per_vehicle([SPEED_CAP_KMH[name] for name in names])),
        "kx_MN_per_m": per_vehicle([v.kx_N_per_m / 1e6 for v in presets]),
        "ky_MN_per_m": per_vehicle([v.ky_N_per_m / 1e6 for v in presets]),
        "cant_mm": row_inputs["cant_mm"].astype(float),
        "friction": np.array(friction, dtype=float),
        "hardness_HB": row_inputs["hardness_HB"].astype(float),
        "rail_wear_mm": row_inputs["rail_wear_mm"].astype(float),
        "lubrication": lubrication,
    }


#: The surrogate targets the risk needs, for both rails (``low_`` prefix on the low rail).
RISK_TARGETS = ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT", "di_per_axle", "fi_surf",
                "tgamma_N")


def _rail_column(name: str, rail: str) -> str:
    return RAIL_PREFIXES[rail] + name


def _check_targets(answers) -> None:
    """A one-line error naming the risk targets a model does not answer."""
    missing = [column for name in RISK_TARGETS for column in (name, _rail_column(name, "low"))
               if column not in answers]
    if missing:
        raise ValueError(f"the model does not answer {', '.join(missing)}: the planner needs "
                         f"{', '.join(RISK_TARGETS)} for both rails (train them with "
                         "--targets, high and low_ rail)")


def _predictions(model, queries: dict[str, np.ndarray]) -> Mapping[str, np.ndarray]:
    """The model's answers to the queries, column name -> array.

    A surrogate answers the arrays directly (``predict_columns``); any other
    model (a calibrated or simulator model) through ``predict_frame``.
    """
    predict_columns = getattr(model, "predict_columns", None)
    if predict_columns is not None:
        return predict_columns(queries)
    frame = model.predict_frame(pd.DataFrame(queries))
    return {name: frame[name].to_numpy() for name in frame.columns}


def risk_columns(network, model, z: float = RISK_Z) -> dict[str, np.ndarray]:
    """The risk quantities of every row of a validated network, in row order.

    The array core of :func:`curve_risk`, without the network's own columns
    and without ranking (see :func:`risk_order`).

    Parameters
    ----------
    network : DataFrame or mapping of str to ndarray
        Validated network (:func:`planner.network.load_network` or
        :func:`planner.network.validate_records`).
    model : surrogate
        As :func:`curve_risk`.
    z : float
        Quantile of the conservative ranking.

    Returns
    -------
    dict of str to ndarray
        The columns :func:`curve_risk` adds, but ``risk_rank``, one entry per
        network row, in the order :func:`curve_risk` gives them.
    """
    queries = _query_columns(network)
    answers = _predictions(model, queries)
    _check_targets(answers)
    rows = queries["row"]
    rail = np.asarray(network["rail"])
    n = len(rail)
    high = rail[rows] == "high"

    def answer(name):
        return np.where(high, np.asarray(answers[name], dtype=float),
                        np.asarray(answers[_rail_column(name, "low")], dtype=float))

    def total(values):
        return np.bincount(rows, weights=values, minlength=n)

    share = queries["share"]
    axle_t = queries["axle_load_kN"] / GRAVITY_M_PER_S2
    crack_part = share * np.clip(answer("crack_growth_mm_per_MGT"), 0.0, None)
    fi_surf = np.full(n, -np.inf)
    np.maximum.at(fi_surf, rows, answer("fi_surf"))
    # the vehicle of each row with the largest crack-growth contribution (first on ties)
    order = np.lexsort((-crack_part, rows))
    first = order[np.searchsorted(rows[order], np.arange(n))]
    in_domain = np.asarray(answers["in_domain"], dtype=bool)
    notes = np.full(n, "", dtype=object)
    for i in np.flatnonzero(~in_domain):
        note = f"{queries['vehicle'][i]}: {answers['domain_note'][i]}"
        notes[rows[i]] = f"{notes[rows[i]]}; {note}" if notes[rows[i]] else note

    crack = total(crack_part)
    wear = total(share * np.clip(answer("natural_wear_mm_per_MGT"), 0.0, None))
    removal = np.clip(crack - wear, 0.0, None)
    di_net = total(share * answer("di_per_axle") * 1e6 / axle_t)
    with np.errstate(divide="ignore"):
        to_initiation = np.where(di_net > 0, 1.0 / di_net, np.inf)
    crack_std = np.sqrt(total((share * answer("crack_growth_mm_per_MGT_std")) ** 2))
    mgt_per_year = np.asarray(network["mgt_per_year"], dtype=float)
    depth = np.asarray(network["crack_depth_mm"], dtype=float)
    net_per_year = removal * mgt_per_year
    depth_in_1y = depth + net_per_year
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        to_limit = np.where(depth >= CRACK_LIMIT_MM, 0.0,
                            np.where(net_per_year > 0, (CRACK_LIMIT_MM - depth) / net_per_year,
                                     np.inf))
    risk = {
        "crack_growth_mm_per_MGT": crack,
        "crack_growth_mm_per_MGT_std": crack_std,
        "natural_wear_mm_per_MGT": wear,
        "natural_wear_mm_per_MGT_std": np.sqrt(
            total((share * answer("natural_wear_mm_per_MGT_std")) ** 2)),
        "magic_wear_rate_mm_per_MGT": crack,
        "artificial_removal_mm_per_MGT": removal,
        "grinding_needed": (removal > 0) | (depth >= CRACK_LIMIT_MM),
        "years_to_crack_limit": to_limit,
        "di_per_MGT": np.clip(di_net, 0.0, None),
        "di_net_per_MGT": di_net,
        "wear_dominated": di_net < 0,
        "MGT_to_initiation": to_initiation,
        "fi_surf": fi_surf,
        "tgamma_N": total(share * answer("tgamma_N")),
        "dominant_vehicle": np.where(crack > 0, queries["vehicle"][first], ""),
        "in_domain": np.bincount(rows, weights=~in_domain, minlength=n) == 0,
        "domain_note": notes,
        "crack_depth_in_1y_mm": depth_in_1y,
        "severity_in_1y": severity_category(crack_surface_length_mm(depth_in_1y, params=_DAMAGE)),
    }
    risk["driver"] = np.array(_drivers(depth, risk, np.asarray(network["lubrication"])),
                              dtype=object)
    risk["risk_mm_per_year"] = (crack + z * crack_std) * mgt_per_year
    return risk


def risk_order(network, risk: Mapping[str, np.ndarray], groups: np.ndarray | None = None
               ) -> np.ndarray:
    """Row positions in the order a planner acts on them (the order of :func:`curve_risk`).

    Rows that need artificial removal (``grinding_needed``) come first; then
    rows by ``years_to_crack_limit`` (shortest first), then by
    ``risk_mm_per_year`` (the conservative magic wear rate per year), the
    artificial removal needed and ``di_net_per_MGT`` (largest first), then
    rail and curve id.

    Parameters
    ----------
    network : DataFrame or mapping of str to ndarray
        The rows' ``curve_id`` and ``rail``.
    risk : mapping of str to ndarray
        :func:`risk_columns` of the same rows.
    groups : ndarray of int, optional
        A group number per row (the request of a row in a batch): rows are
        ordered group by group, ascending.

    Returns
    -------
    ndarray of int
    """
    keys = [np.asarray(network["curve_id"]).astype(str), np.asarray(network["rail"]),
            -risk["di_net_per_MGT"], -risk["artificial_removal_mm_per_MGT"],
            -risk["risk_mm_per_year"], risk["years_to_crack_limit"],
            ~np.asarray(risk["grinding_needed"], dtype=bool)]
    if groups is not None:
        keys.append(groups)
    return np.lexsort(keys)


def curve_risk(network: pd.DataFrame, model, z: float = RISK_Z) -> pd.DataFrame:
    """Risk table: the network's rows with rates, uncertainty, domain flag and rank.

    Parameters
    ----------
    network : DataFrame
        Validated network (see :func:`vehicle_queries`), with ``rail``
        ("high"/"low"), ``mgt_per_year`` and ``crack_depth_mm``.
    model : surrogate
        A fitted surrogate whose ``predict_frame`` answers the high-rail
        targets (``crack_growth_mm_per_MGT``, ``natural_wear_mm_per_MGT``,
        ``di_per_axle``, ``fi_surf``, ``tgamma_N``) and their ``low_``
        versions, with ``<target>_std`` and ``in_domain``.
    z : float
        Quantile of the conservative ranking.

    Returns
    -------
    DataFrame
        The network's columns plus ``crack_growth_mm_per_MGT`` (and ``_std``),
        ``natural_wear_mm_per_MGT`` (and ``_std``), ``magic_wear_rate_mm_per_MGT``,
        ``artificial_removal_mm_per_MGT``, ``grinding_needed`` (artificial
        removal needed, or the crack at the limit already),
        ``years_to_crack_limit`` (years until the crack reaches
        :data:`CRACK_LIMIT_MM` at the net rate; infinite where wear keeps up),
        ``di_per_MGT`` (damage index accumulated per MGT, 0 where
        wear-dominated), ``di_net_per_MGT`` (signed, negative where natural
        wear removes the damage), ``wear_dominated``, ``MGT_to_initiation``,
        ``fi_surf`` (worst vehicle), ``tgamma_N`` (share-weighted),
        ``dominant_vehicle``, ``in_domain``, ``domain_note``,
        ``crack_depth_in_1y_mm``, ``severity_in_1y``, ``driver``,
        ``risk_mm_per_year`` (the conservative magic wear rate per year,
        mm/year) and ``risk_rank`` (1 = act first), sorted by rank
        (:func:`risk_order`).
    """
    risk = risk_columns(network, model, z)
    order = risk_order(network, risk)
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(1, len(order) + 1)
    base = network.reset_index(drop=True)
    table = pd.DataFrame({**{name: base[name] for name in base.columns}, **risk,
                          "risk_rank": rank})
    return table.take(order).reset_index(drop=True)


def _drivers(depth: np.ndarray, risk: Mapping[str, np.ndarray], lubrication: np.ndarray
             ) -> list[str]:
    """One-line explanation of each row's risk (crack depth in mm, the risk quantities)."""
    drivers = []
    columns = ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT",
               "artificial_removal_mm_per_MGT", "di_per_MGT", "fi_surf")
    for depth_mm, crack, wear, removal, di, fi, state in zip(
            depth.tolist(), *(risk[name].tolist() for name in columns), lubrication.tolist()):
        if depth_mm >= CRACK_LIMIT_MM:
            text = f"already cracked {depth_mm:.2f} mm deep"
        elif crack <= 0 and di <= 0:
            text = ("wear-dominated: natural wear removes damage" if wear > 0
                    else "too little creep for damage")
        elif removal > 0:
            text = f"crack growth {crack:.3g} outpaces natural wear {wear:.3g} mm/MGT"
        else:
            text = "natural wear keeps up with crack growth"
        if fi > 0:
            text += "; surface shakedown limit exceeded"
        if state == "greased":
            text += "; lubricated"
        drivers.append(text)
    return drivers
