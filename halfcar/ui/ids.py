"""Component ids of the dashboard, in one place.

The ids of the parameter controls double as the URL query keys (``?m=…&p=…``),
so they are spelled exactly as the paper's symbols.
"""

# --- parameter controls (also URL query keys) --------------------------------
M = "m"
P = "p"
K = "k"
C = "c"
KR = "kR"
Y0 = "y0"
OMEGA = "omega"
Y02 = "y02"
IX = "Ix"
M1 = "m1"
M2 = "m2"
KT = "kt"
B = "b"
T_END = "t_end"
SPEED = "v"  # vehicle speed [km/h]: sets omega by eq. 13 when DRIVE is ticked

#: Sliders of the design card (in display order).
SLIDERS = (M, P, K, C, KR, Y0, OMEGA, Y02, SPEED)
#: Number boxes of the collapsed "more parameters" group.
MORE = (IX, M1, M2, KT, B, T_END)

# --- other controls (also URL query keys) -------------------------------------
UNEQUAL = "unequal"  # checklist: right road amplitude set on its own
PHASE_PAIR = "phase"  # radio: "wheels" (Fig. 5) | "body" (Fig. 6)
WAVELENGTH = "T"  # dropdown: wavelength of the lift-off map's speed axis [m]
THRESHOLD = "thr"  # number: x/y0 above which a speed band is to be avoided
PRESENT = "present"  # checklist: presentation mode
VIEW = "view"  # radio: which view presentation mode shows
START = "start"  # radio: a run starts "rest" (the paper) | "steady" (on the converged orbit)
WINDOW = "window"  # checklist: overlay the paper's window measurement on the steady frequency response
BIF_COORD = "coord"  # radio: coordinate of the bifurcation diagram, "x" | "phi" | "x1" | "x2"
DRIVE = "drive"  # checklist: omega from the vehicle speed SPEED on the road wavelength WAVELENGTH (eq. 13)
PMAP_GRID = "pgrid"  # radio: grid of the periodicity map, "coarse" | "medium" | "fine"
LAG = "lag"  # slider: the right road lags the left by this phase [rad] (0 in phase, pi pure roll)

# --- the road selector of the ride view (halfcar/ui/roads.py; also URL query keys) ---------------
ROAD = "road"  # radio: "sine" | "iso" | "bump" | "pothole"
RIDE_SPEED = "speed"  # slider: driving speed over a profile road [km/h]
ISO_CLASS = "class"  # radio: ISO 8608 class A-H
ISO_LENGTH = "length"  # number: length of the ISO profile [m]
SEED = "seed"  # number: random seed of the ISO profile
TRACKS = "tracks"  # radio: "identical" | "independent" | "correlated"
BUMP_LEN = "bump_len"  # slider: bump length [m]
BUMP_H = "bump_h"  # slider: bump height [m]
BUMP_WHEELS = "bump_wheels"  # radio: "both" | "left" | "right"
HOLE_LEN = "hole_len"  # slider: pothole length [m]
HOLE_D = "hole_d"  # slider: pothole depth [m]
HOLE_WHEELS = "hole_wheels"  # radio: "both" | "left" | "right"
RATTLE = "rattle"  # number (ride card head): rattle-space limit of the suspension travel [m]
ROAD_SELECT = "road-select"  # the selector's box (its class names the selected kind)
#: The road selector's controls, in display order.
ROAD_CONTROLS = (ROAD, RIDE_SPEED, ISO_CLASS, ISO_LENGTH, SEED, TRACKS, BUMP_LEN, BUMP_H, BUMP_WHEELS,
                 HOLE_LEN, HOLE_D, HOLE_WHEELS)

# --- structure -----------------------------------------------------------------
URL = "url"
STORE = "params-store"
#: Sub-stores of STORE by dependency (written by the same callback, only when they change).
STORE_TIME = "store-time"
STORE_SWEEP = "store-sweep"
STORE_VEHICLE = "store-vehicle"
STORE_POINT = "store-point"
STORE_RIDE = "store-ride"
VIEW_TOKENS = "view-tokens"  # hidden: JSON of the token each view will carry once up to date
#: Written by assets/visibility.js: {"visible": [views on screen], "stale": [of those, not up to date]}.
VISIBLE = "visible-views"
FIRST_DRAWN = "first-drawn"  # hidden: JSON list of the views the page load drew (the first screen)
#: Written by assets/visibility.js: {"n": report} once every view that report named stale is drawn.
SETTLED = "settled-views"
PRESET = "preset"  # pattern-matching id type: {"type": PRESET, "index": name}
PRESET_VIEWS = "preset-views"  # hidden: JSON {preset: view} of the view each preset brings into sight
PRESET_SCROLL = "preset-scroll"  # store written by the client-side scroll to a preset's view (unused data)
RESET = "reset"
MORE_DETAILS = "more-details"
ROOT = "root"
#: Written by assets/screen.js: {"narrow": bool} (a phone-sized screen: one column, the panel a drawer).
SCREEN = "screen"
#: Written by the state callback: {"present": bool, "narrow": bool, "key": theme key}; every view reads it.
MODE = "mode-store"
PANEL = "panel"  # store {"open": bool}: the control panel shown (a drawer on a phone)
PANEL_TOGGLE = "panel-toggle"  # button in the top bar
PANEL_CLOSE = "panel-close"  # button in the drawer
PANEL_SHADE = "panel-shade"  # the dimmed page behind the drawer (a click closes it)
OMEGA_READOUT = "omega-readout"  # "omega = 2 pi v / (3.6 T) = ..." under the speed slider
PLAY_OMEGA = "play-omega"  # button: step omega across the slider's range (assets/playomega.js)
OMEGA_PLAN = "omega-plan"  # store: the frequencies play-omega visits, once the server has them ready
OMEGA_PREFETCH = "omega-prefetch"  # store: a request to prepare them (written by assets/playomega.js)
STUDIES_LINK = "studies-link"  # link to the design-studies card

# --- A/B comparison, export, sharing (halfcar/ui/baseline.py, halfcar/ui/views/compare.py) -----------
BASE = "base"  # URL key of the pinned design: base=k:15000,y0:0.1,omega:20 (halfcar/ui/baseline.py)
BASELINE = "baseline-store"  # store: the pinned design's text (the URL's base=), or None
PIN = "pin"  # button: pin the current design as the baseline
UNPIN = "unpin"  # button: clear the baseline
PIN_NOTE = "pin-note"  # the pinned design in words (control panel)
COPY_LINK = "copy-link"  # dcc.Clipboard: copies the page's full URL
COMPARE_TABLE = "compare-table"  # the metrics table of the comparison view (carries its token as data-token)
DOWNLOAD_COMPARE_BTN = "download-compare-btn"
DOWNLOAD_COMPARE = "download-compare"
#: Class of the PNG / SVG export buttons in a card head (assets/export.js downloads the card's figure).
EXPORT = "export"

# --- views -----------------------------------------------------------------------
#: The registry of the views, in display order: the keys are the card indices, the values of
#: the presentation-mode selector and of the URL's ``view=``; each names its module
#: ``halfcar/ui/views/<key>.py``.  Adding a view is adding its key here (and its modules).
VIEWS = ("time", "car", "phase", "ride", "freq", "bifurcation", "speed", "liftoff", "periodicity", "compare")
#: Views whose graph has an id of its own (the moving car and the comparison table are not plotly graphs).
GRAPH_IDS = {"car": "car-animation", "compare": "compare-table"}


def figure_id(view: str) -> str:
    """The id of a view's graph: ``fig-<view>``, or its own (:data:`GRAPH_IDS`)."""
    return GRAPH_IDS.get(view, f"fig-{view}")


FIG_TIME = "fig-time"
CAR_ANIMATION = "car-animation"  # the moving car (an SVG, animated by assets/car.js)
FIG_PHASE = "fig-phase"
FIG_RIDE = "fig-ride"
FIG_FREQ = "fig-freq"
FIG_BIF = "fig-bifurcation"
FIG_SPEED = "fig-speed"
FIG_LIFTOFF = "fig-liftoff"
FIG_PMAP = "fig-periodicity"
FIGURES = tuple(figure_id(v) for v in VIEWS)
VIEW_FIGURES = "view-figures"  # hidden: JSON {view: graph id} of the views, for assets/visibility.js
BANDS_TABLE = "bands-table"
CARD = "card"  # pattern-matching id type of the view cards: {"type": CARD, "index": view}

# --- status and export -------------------------------------------------------------
STATUS = "status"
STATUS_PARAMS = "status-params"
STATUS_TIME = "status-time"
STATUS_SWEEP = "status-sweep"
DOWNLOAD_TIME_BTN = "download-time-btn"
DOWNLOAD_SWEEP_BTN = "download-sweep-btn"
DOWNLOAD_TIME = "download-time"
DOWNLOAD_SWEEP = "download-sweep"
DOWNLOAD_WINDOW_BTN = "download-window-btn"  # the paper's window sweep (the steady one is DOWNLOAD_SWEEP)
DOWNLOAD_WINDOW = "download-window"
#: The frequency view's two steps (halfcar/ui/views/freq.py): the quick answer to a new car writes a request
#: {"token", "window", "at"} here, and the second request (the steady sweep) answers into FREQ_FILLED, from
#: where the page paints it only if it is still the figure it expects (assets/freqfill.js).
FREQ_FILL = "freq-fill"
FREQ_FILLED = "freq-filled"
DOWNLOAD_BIF_BTN = "download-bif-btn"
DOWNLOAD_BIF = "download-bif"
DOWNLOAD_RIDE_BTN = "download-ride-btn"
DOWNLOAD_RIDE = "download-ride"
RIDE_TABLE = "ride-table"  # the ride view's metric table (under its graph)
#: Pattern-matching id type of the views' "what you see" lines: {"type": CAPTION, "index": view}.
CAPTION = "caption"

# --- the moving car (halfcar/ui/views/car.py, assets/car.js) ----------------------------------------
PLAY = "play"  # button: play / pause the animation
CAR_SPEED = "car-speed"  # range input: playback speed, 0.1x to 1x of real time
CAR_SCRUB = "car-scrub"  # range input: the time shown [s]
CAR_SCALE = "car-scale"  # radio: displacements drawn x1, x2, x5, x10, x20
CAR_DATA = "car-data"  # store: the run to animate and the drawing (assets/car.js reads it)
CAR_CLOCK = "car-clock"  # the time shown and the wheels' contact, in words

# --- bifurcation view (halfcar/ui/views/bifurcation.py) --------------------------------------------
BIF_RUN = "bif-run"  # button: compute the diagram (background job)
BIF_CANCEL = "bif-cancel"
BIF_PROGRESS = "bif-progress"  # html.Progress: value = frequencies done, max = frequencies in all
BIF_PROGRESS_TEXT = "bif-progress-text"
BIF_REQUEST = "bif-request"  # store: {"token": ...} written when the view on screen needs the job run

# --- periodicity map view (halfcar/ui/views/periodicity.py) --------------------------------------------
PMAP_RUN = "pmap-run"  # button: compute the map (background job)
PMAP_CANCEL = "pmap-cancel"
PMAP_PROGRESS = "pmap-progress"  # html.Progress: value = amplitude rows done, max = rows in all
PMAP_PROGRESS_TEXT = "pmap-progress-text"
PMAP_REQUEST = "pmap-request"  # store: {"token": ..., "grid": ...} written when the view on screen needs it
DOWNLOAD_PMAP_BTN = "download-pmap-btn"
DOWNLOAD_PMAP = "download-pmap"

# --- design studies panel (halfcar/ui/studies.py) ------------------------------------
STUDY_PANEL = "study-panel"
STUDY_KIND = "study-kind"  # radio: "p" (mass centre) | "kR" (anti-roll) | "y0" (road amplitude)
STUDY_ROW = "study-row"  # pattern-matching id type of the input rows: {"type": STUDY_ROW, "index": kind}
STUDY_P_FROM = "study-p-from"  # mass-centre ratio, first value [-]
STUDY_P_TO = "study-p-to"  # mass-centre ratio, last value [-]
STUDY_P_COUNT = "study-p-count"  # number of p values
STUDY_KR_VALUES = "study-kr-values"  # text: kR values [N m/rad], comma separated
STUDY_Y0_VALUES = "study-y0-values"  # text: y0 values [m], comma separated
STUDY_THRESHOLD = "study-threshold"  # roll threshold of the danger zones [deg]
STUDY_RUN = "study-run"
STUDY_CANCEL = "study-cancel"
STUDY_PROGRESS = "study-progress"  # html.Progress: value = sweeps done, max = sweeps in all
STUDY_PROGRESS_TEXT = "study-progress-text"
STUDY_MESSAGE = "study-message"  # the outcome: an error, or the summary table
STUDY_RESULT = "study-result"  # container of the result figures (hidden until a study has run)
STUDY_FIG = "study-fig"  # roll vs omega per value, danger zones
STUDY_FIG_SUMMARY = "study-fig-summary"  # peak roll vs the parameter (Fig. 15) / amplitude study
STUDY_Y0 = "study-y0"  # road amplitude of the mass-centre and anti-roll studies [m]
STUDY_DONE = "study-done"  # store: the inputs of the result on screen (to mark it stale)
STUDY_STALE = "study-stale"  # the note shown when the inputs changed since the result
