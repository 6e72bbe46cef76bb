# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  cellcal_version: "0.1.0 (6e2aa36-dirty)"
  dataset: "/tmp/cellcal_test_Jkrhvq/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08365113668653605, -0.0006888195723611483, -0.0012179709505288215], quaternion_wxyz: [0.9999959566793196, -0.001077220389321792, -0.0015859250506919885, 0.0021002530749312577]},
      sigma_rotation_deg: [0.11549073721169582, 0.10544633576304616, 0.022202912585042877], sigma_translation_mm: [0.16931990766583777, 0.13932594883391403, 0.6127912383565928],
      covariance: [4.063020769304064e-06, 1.158928957087107e-07, 2.511076814532406e-07, 5.677299956188275e-08, -2.060302594253732e-08, -2.921340954141062e-07, 1.1589289570871098e-07, 3.387019683879097e-06, 3.7726807424666404e-09, 3.457574843248955e-08, 8.24388836150694e-09, -8.914043097875364e-08, 2.5110768145324017e-07, 3.7726807424667504e-09, 1.5016704450364296e-07, 6.563352941629076e-09, 4.6228220734024746e-09, -2.9026397387771695e-08, 5.677299956188343e-08, 3.4575748432490586e-08, 6.5633529416290304e-09, 2.8669231131967827e-08, -2.247284260365052e-09, -4.122958917488122e-08, -2.0603025942537352e-08, 8.243888361506692e-09, 4.622822073402486e-09, -2.247284260364984e-09, 1.9411720018470436e-08, 9.148963621565444e-09, -2.921340954141067e-07, -8.914043097875311e-08, -2.9026397387771576e-08, -4.122958917488122e-08, 9.148963621565277e-09, 3.7551310180660637e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 1.189910e-14 <= 1.000000e-12"
  initial_cost: 715.0951471872162
  final_cost: 1337.5928918622817
  iterations: 65
  rounds: 22
  seconds: 0.102912363
  residuals: 2828
  sigma0: 1.0017212837307996
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203559065, fy_px: 534.186726870127, cx_px: 342.84407525523386, cy_px: 233.71872813990328, distortion: [-0.2758811554594066, 0.004848517871249528, 0.001251575921399817, 1.5215763031294675e-05, 0.18014028229919188], sigma: {source: declared, fx_px: 0.6266484597915618, fy_px: 0.6361849278126702, cx_px: 0.580793522639434, cy_px: 0.6451001215930181, distortion: [0.006786437386302781, 0.05204184884126564, 0.0001437071394361817, 0.0001759392016960889, 0.11143519325951771]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328595825, fy_px: 540.3217904897728, cx_px: 329.09844088390963, cy_px: 246.12868727608023, distortion: [-0.29377912308491194, 0.14579561490689086, -0.0006669542115417804, 0.0006708939827244392, -0.07008823766380189], sigma: {source: declared, fx_px: 0.9273639003425751, fy_px: 0.8814863691484055, cx_px: 0.8785999273876035, cy_px: 0.9151326734324785, distortion: [0.005427719007786063, 0.024767046187150924, 0.0001716358045972735, 0.0004004927303047136, 0.03572131963735042]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999901786023, -0.0004419654634638172, 3.2701785262096285e-05, 5.0066446894519694e-06, 2.441697095999247e-06, 3.184852277533181e-05, 0.00015187443327535662]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.999999533304324, 0.0007607792274579677, -0.00046527277690840054, 0.00037165487243620446, 3.946115747488884e-05, 6.445791008905072e-05, 4.5204003930688656e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992169250391, 0.0009853831229663856, 0.0007678780791156134, 7.438188577705838e-05, 2.5870579639910432e-05, 3.167170739797504e-05, -0.00028064168822613584]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994944825281, -0.0008712068039310799, 0.0004972564156636849, -6.906120739687553e-05, 8.317647221645946e-05, 1.6514329830533496e-05, -0.00010166005940697207]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994556654662, 0.0005681643318384248, 0.0008691855625630655, -0.00010185539206063491, 0.00016819915947715008, -9.887659207700465e-05, -0.00018431755800150625]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.999999467792293, 0.00029905325784501956, 0.000959228890372815, 0.00023422684714666437, -1.1368503546055056e-05, 0.00022904752555430785, 0.0001169713341533514]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.9999994634272207, 0.0009711767005310434, 0.00034823273019571007, 9.324726153149694e-05, 9.064587093809233e-06, 4.961477234390227e-05, 0.00021727785721968286]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989307114783, 0.00020696890457625128, -0.0011946240748458806, -0.0008176876495766111, 6.747423002385093e-05, 0.0001270931472006544, -1.996500730371322e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995580265532, 0.0006497775073844308, -0.0006653034542492711, -0.00013822880689805223, 1.670914050642945e-05, 4.301239786134335e-06, 3.4573551245130796e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995586227511, -6.029575081818995e-05, -0.0009287323621123145, 0.00012874363744312623, 1.0595041425869251e-05, 1.51659128972641e-05, 6.957803434726786e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996935900052, 0.00037825731503168293, 0.0006848948007616224, -2.569848357915825e-05, 8.168572394700533e-05, -0.00010026938531979479, -0.00012166018975010232]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999887774847, -5.120258510298189e-05, 9.27117789382152e-05, 0.00010596155517398393, 2.622922382628471e-05, 3.6252496038949836e-05, 0.00010575874685102724]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.9999992892725517, -0.0005849044906394259, -0.001004517626944781, 0.00026511406153728747, 9.334851061964133e-06, -1.0950451193491221e-05, 1.8797874649803315e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865023889, max_radius: 0.6616250240921001}
  right: {cells_seen: 29, cells: 40, min_radius: 0.03102370137924762, max_radius: 0.8087748929772396}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16302247627692273}
  per_camera:
    left: {points: 687, rms_px: 0.12654563363994767}
    right: {points: 688, rms_px: 0.1926746107677381}
  per_target:
    chess: {points: 1375, rms_px: 0.16302247627692273}
  per_snapshot:
    1: {points: 106, rms_px: 0.1508289053146118}
    2: {points: 96, rms_px: 0.18925706762985547}
    3: {points: 108, rms_px: 0.16539228647533824}
    4: {points: 108, rms_px: 0.1514022539201401}
    5: {points: 105, rms_px: 0.14813882818568905}
    6: {points: 108, rms_px: 0.18538788883280133}
    7: {points: 105, rms_px: 0.14985277493238242}
    8: {points: 107, rms_px: 0.24157426185480063}
    9: {points: 105, rms_px: 0.14597802314114242}
    11: {points: 108, rms_px: 0.1269571047685392}
    12: {points: 108, rms_px: 0.1562022201221494}
    13: {points: 103, rms_px: 0.150618154194171}
    14: {points: 108, rms_px: 0.12525083068190512}
noise:
  mode: estimated
  variance_iterations: 17
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.12997336613549235, used: 0.12997336613549235, agrees_with_declared: false, sigma_of_estimate: 0.002552026618029985, redundancy: 1302.425884852543, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.13937708333069135, used: 0.13937708333069135, agrees_with_declared: false, sigma_of_estimate: 0.0027344085238550585, redundancy: 1304.8803127999056, residuals: 1376, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.04656751281158009, estimated: 0.076085147205084, used: 0.076085147205084, agrees_with_declared: false, sigma_of_estimate: 0.01103898036606048, redundancy: 29.30825764939787, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10075062357848528, estimated: 0.13027707393176455, used: 0.10075062357848528, agrees_with_declared: true, sigma_of_estimate: 0.017441893737473756, redundancy: 31.237021773556812, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.7957419355025488}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.7575769257291065}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273656506933493}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6640617387262604}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.223500859033786}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298500508696458}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241938027247181}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.309044872552435}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.293132355582509}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4966702651426833}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.2552714410965065}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.516862777130608}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.128173163877428}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.319811549906705}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.960589453903451}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3365106309846557}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5023485277597355}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1097394133404437}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0289807404333475}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5026944755510732}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.4682774127722475}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7487875558462173}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.33405253762179}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4681138902006288}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.0487067784923567}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8802188410456971}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.782124733306072}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.163318581735617}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.807844364753439}
drop_influence:
  all_shift_sigmas: 0.20563092116875742
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.04069461880236739, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.03805239829500156, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11520567512177625, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.04031270843834667, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09092720273439134, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.05387768006662066, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.06366898429488407, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.045146651481548755, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.0319477813919394, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.015084570003355467, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
model_check:
  intrinsics_refined: false
  intrinsics:
    - camera: left
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 16.98775429825855
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx +0.7 px, fy +0.7 px, cx -0.4 px, cy +0.4 px"
      frames:
        - {frame: camera/right, translation_mm: [-0.011282522072636837, -0.02694158211238641, 0.2628944089459627], rotation_deg: [0.03433111677194077, 0.04329029826319249, -0.0002526619413035499], sigmas: 0.429011370415483}
    - camera: right
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 25.59663049727351
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx -2.8 px, fy -2.6 px, cx -1.7 px, cy +2.5 px"
      frames:
        - {frame: camera/right, translation_mm: [-0.4299900613168138, 0.06731217194536578, 1.6982168748056528], rotation_deg: [-0.25480601138054126, -0.10075487674457898, -0.02751924814032361], sigmas: 2.771281259438364}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.20316665730795888, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.019740107670476417, rotation_rms_deg: 0.00438736052133145, translation_rms_mm: 0.008041058589953888, temporal_correlation: 0.12276248588168409, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.075636639858445, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.10700499366198328, rotation_rms_deg: 0.04656751281158009, translation_rms_mm: 0.10075062357848528, temporal_correlation: -0.04795444050774862, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.003445530279281
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.002870552
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.75263816152167, factor: 1.0919428707979801}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9257699335091567, rotation_share: 0.9489174726901015}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera right's intrinsics (/tmp/cellcal_test_Jkrhvq/dataset/right.yml) come from a calibration that used 1 image(s) it flagged as outliers itself (/work/main/../shared/datasets/real/opencv_chessboard/right05.jpg)", advice: "calibrate right again without them (cellcal intrinsics leaves flagged images out by default; add images if too few were left), or refine its intrinsics here (--refine_intrinsics)"}
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.139 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its views' shared errors are systematic, not random: they grow with where the target is in its view (F = 8 over 13 views; along the depth +0.33 % of the distance, about a focal length off by as much): its intrinsics or lens model do not fit; within 3 sigmas of its declared focal length (0.17 %), whose uncertainty the sigmas carry", advice: ""}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
