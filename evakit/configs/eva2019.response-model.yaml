# Simulated participants of study eva2019, fitted by evakit (evakit power --fit).
# Do not edit by hand: refit instead. Format: docs/power.md.
format: evakit-response-model/1
study: eva2019
provenance:
  evakit_version: 0.1.0
  date: '2026-12-15'
  data_source: Randhavane et al., SAP 2019, Table 3 (Friedman chi2) and Table 5 (Wilcoxon p), 30 participants
    (shared/data/paper_tables/table3_friedman.csv, table5_wilcoxon.csv)
  method: 'per scenario x item: the condition effects under which simulated studies of the same size report
    the observed statistics (median), bounded Nelder-Mead on common random numbers; docs/power.md'
  objective: sum over cells of FRIEDMAN_WEIGHT (sqrt(median chi2) - sqrt(chi2 observed))^2 + sum over
    reported pairs (median signed z - observed z)^2 (one-sided where p is an upper bound) + DECISION_WEIGHT
    x squared shortfall of each median from the side of its significance threshold the observed decision
    is on, by DECISION_MARGIN; FRIEDMAN_WEIGHT = 2.0, DECISION_WEIGHT = 10.0, DECISION_MARGIN = 0.25 z
  objective_value: 2.170433
  participants: 30
  replicates: 1000
  seed: 2019
  seconds: 14.76
  fixed: ['participant_sd, noise_sd, item_effects, scenario_effects, cutpoints: not identified by rank
      statistics; kept from the base model (evakit''s Fig. 8-shaped levels, noise SD = the latent unit,
      cut-points 1 apart)']
  command: evakit power configs/eva2019.yaml --fit --write-model configs/eva2019.response-model.yaml --force
participant_sd: 0.6
noise_sd: 1.0
item_effects: {Q1: 0.3, Q2: -0.6, Q3: -0.8, Q4: 0.0, Q5: -0.2}
scenario_effects: {crossing: 0.1, garden: 0.0, parking: 0.1, scifi: -0.1}
cutpoints:
  Q1: [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
  Q2: [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
  Q3: [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
  Q4: [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
  Q5: [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
cell_effects:
  crossing:
    Q1: {baseline: 0.0, eva-o: 0.63805, eva-g: 0.900186}
    Q2: {baseline: 0.0, eva-o: 0.558945, eva-g: 1.463729}
    Q3: {baseline: 0.0, eva-o: 0.7577, eva-g: 1.574602}
    Q4: {baseline: 0.0, eva-o: 0.639311, eva-g: 1.045248}
    Q5: {baseline: 0.0, eva-o: 0.96347, eva-g: 1.745483}
  garden:
    Q1: {baseline: 0.0, eva-o: 0.3003, eva-g: 0.554371}
    Q2: {baseline: 0.0, eva-o: 0.473815, eva-g: 1.74278}
    Q3: {baseline: 0.0, eva-o: 0.817009, eva-g: 1.889848}
    Q4: {baseline: 0.0, eva-o: 0.615681, eva-g: 0.97653}
    Q5: {baseline: 0.0, eva-o: 2.065434, eva-g: 2.617823}
  parking:
    Q1: {baseline: 0.0, eva-o: 0.41731, eva-g: 1.048069}
    Q2: {baseline: 0.0, eva-o: 0.192138, eva-g: 1.8114}
    Q3: {baseline: 0.0, eva-o: 0.300995, eva-g: 1.384239}
    Q4: {baseline: 0.0, eva-o: 1.014763, eva-g: 1.654951}
    Q5: {baseline: 0.0, eva-o: 1.07595, eva-g: 2.277707}
  scifi:
    Q1: {baseline: 0.0, eva-o: 0.192062, eva-g: 0.354557}
    Q2: {baseline: 0.0, eva-o: 0.361057, eva-g: 1.739121}
    Q3: {baseline: 0.0, eva-o: 0.399997, eva-g: 1.626548}
    Q4: {baseline: 0.0, eva-o: 0.434566, eva-g: 0.928249}
    Q5: {baseline: 0.0, eva-o: 1.187512, eva-g: 2.980344}
fit:
  crossing:
    Q1:
      objective: 0.050452
      chi2_target: 9.75
      chi2_median: 9.83317
      z_targets: [2.365618, 2.807034, 0.988312]
      z_medians: [2.154969, 2.866445, 0.956871]
      shape_from_item: false
    Q2:
      objective: 0.061265
      chi2_target: 19.58
      chi2_median: 20.463528
      z_targets: [2.085764, 3.480756, 3.090232]
      z_medians: [1.973821, 3.93222, 2.919245]
      shape_from_item: false
    Q3:
      objective: 0.152669
      chi2_target: 20.26
      chi2_median: 22.257157
      z_targets: [2.512144, 3.480756, 2.807034]
      z_medians: [2.593369, 4.021194, 2.643958]
      shape_from_item: false
    Q4:
      objective: 0.238076
      chi2_target: 13.77
      chi2_median: 12.429978
      z_targets: [2.074855, 3.290527, 1.089349]
      z_medians: [2.1829, 3.227563, 1.461784]
      shape_from_item: false
    Q5:
      objective: 0.344771
      chi2_target: 23.36
      chi2_median: 25.885144
      z_targets: [3.480756, 3.480756, 2.542699]
      z_medians: [3.032053, 4.224278, 2.614448]
      shape_from_item: false
  garden:
    Q1:
      objective: 1.0e-06
      chi2_target: 4.67
      chi2_median: 4.666667
      z_targets: [-0.0, -0.0, -0.0]
      z_medians: [1.09028, 1.932962, 0.916046]
      shape_from_item: true
    Q2:
      objective: 0.000284
      chi2_target: 26.45
      chi2_median: 26.564847
      z_targets: [1.669593, 3.480756, 3.480756]
      z_medians: [1.67554, 4.201897, 3.648063]
      shape_from_item: false
    Q3:
      objective: 0.074592
      chi2_target: 27.27
      chi2_median: 28.516758
      z_targets: [2.696844, 3.480756, 3.480756]
      z_medians: [2.632488, 4.329153, 3.277623]
      shape_from_item: false
    Q4:
      objective: 0.379262
      chi2_target: 12.3
      chi2_median: 11.31304
      z_targets: [2.226212, 2.512144, 1.405072]
      z_medians: [2.143089, 3.080141, 1.313082]
      shape_from_item: false
    Q5:
      objective: 4.5e-05
      chi2_target: 41.32
      chi2_median: 41.378641
      z_targets: [3.480756, 3.480756, 1.811911]
      z_medians: [4.438167, 4.649034, 1.810197]
      shape_from_item: false
  parking:
    Q1:
      objective: 0.358002
      chi2_target: 15.13
      chi2_median: 12.74
      z_targets: [1.34384, 2.967738, 2.345531]
      z_medians: [1.539024, 3.246139, 2.165807]
      shape_from_item: false
    Q2:
      objective: 1.2e-05
      chi2_target: 30.28
      chi2_median: 30.282169
      z_targets: [0.612813, 3.480756, 3.480756]
      z_medians: [0.609359, 4.29305, 4.12441]
      shape_from_item: false
    Q3:
      objective: 2.7e-05
      chi2_target: 20.17
      chi2_median: 20.176471
      z_targets: [1.135896, 3.480756, 3.290527]
      z_medians: [1.136131, 3.813388, 3.285454]
      shape_from_item: false
    Q4:
      objective: 0.135634
      chi2_target: 24.45
      chi2_median: 23.411152
      z_targets: [2.807034, 3.480756, 2.108358]
      z_medians: [3.135725, 4.096015, 2.159549]
      shape_from_item: false
    Q5:
      objective: 1.1e-05
      chi2_target: 35.04
      chi2_median: 35.06482
      z_targets: [3.290527, 3.480756, 3.480756]
      z_medians: [3.292116, 4.561578, 3.481537]
      shape_from_item: false
  scifi:
    Q1:
      objective: 5.0e-06
      chi2_target: 2.46
      chi2_median: 2.464719
      z_targets: [-0.0, -0.0, -0.0]
      z_medians: [0.630665, 1.210785, 0.600776]
      shape_from_item: true
    Q2:
      objective: 6.2e-05
      chi2_target: 27.3
      chi2_median: 27.339191
      z_targets: [1.34384, 3.480756, 3.480756]
      z_medians: [1.349698, 4.209541, 3.788325]
      shape_from_item: false
    Q3:
      objective: 4.0e-06
      chi2_target: 24.9
      chi2_median: 24.886067
      z_targets: [1.429015, 3.480756, 3.480756]
      z_medians: [1.42935, 4.082919, 3.5608]
      shape_from_item: false
    Q4:
      objective: 0.375259
      chi2_target: 10.53
      chi2_median: 10.544637
      z_targets: [1.926837, 2.575829, 2.04353]
      z_medians: [1.63058, 3.019903, 1.743065]
      shape_from_item: false
    Q5:
      objective: 0.0
      chi2_target: 43.38
      chi2_median: 43.37654
      z_targets: [3.480756, 3.480756, 3.480756]
      z_medians: [3.50213, 4.725914, 4.152075]
      shape_from_item: false
