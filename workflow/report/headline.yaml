dinosaurs:
  - {label: "SMA slope", key: tail_on_leg.biped.sma_tail_on_leg.exact.slope, unit: slope, proceedings: null, claim: null}
footwear: []
seismic: []
equity: []
reservoir: []
