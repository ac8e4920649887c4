format: cloth_servo_suite.recipe/1
tasks:
  ClothPlace-v0:
    method: how
    goal_mode: single
    camera: wide
    env: {}
    dictionary:
      kmeans_dims: 64
      seeds: 0-59
      pairs: final
      n_pairs: 5000
      n_words: 500
    params:
      gain: 0.6344653590623719
      hold_converged: false
provenance:
  task: ClothPlace-v0
  task_env: {}
  search_space:
  - name: goal_mode
    where: recipe
    choices:
    - single
    - sequence
    low: null
    high: null
    log: false
    when: []
    meaning: the goal mode (the task's modes only)
  - name: camera
    where: recipe
    choices:
    - main
    - wide
    low: null
    high: null
    log: false
    when: []
    meaning: the camera of the demonstrations and the servo
  - name: demos
    where: dictionary
    choices:
    - 20
    - 60
    low: null
    high: null
    log: false
    when: []
    meaning: expert demonstrations (seeds 0..demos-1)
  - name: pairs
    where: dictionary
    choices:
    - random
    - final
    - next
    low: null
    high: null
    log: false
    when: []
    meaning: which frames make a word sample
  - name: n_pairs
    where: dictionary
    choices:
    - 5000
    - 15000
    low: null
    high: null
    log: false
    when: []
    meaning: frame pairs sampled
  - name: n_words
    where: dictionary
    choices:
    - 100
    - 300
    - 500
    low: null
    high: null
    log: false
    when: []
    meaning: words of the dictionary
  - name: gain
    where: params
    choices: []
    low: 0.5
    high: 8.0
    log: true
    when: []
    meaning: the servo's gain (1/s)
  - name: stall_speed
    where: params
    choices: []
    low: 0.25
    high: 1.0
    log: true
    when:
    - sequence
    meaning: 'the share of a goal''s first-step speed below which a sequence may move
      on (1: off)'
  - name: hold_converged
    where: params
    choices:
    - false
    - true
    low: null
    high: null
    log: false
    when: []
    meaning: hold still once converged on the last goal
  - name: intermediate_goals
    where: env
    choices:
    - carried
    - lifted+carried
    low: null
    high: null
    log: false
    when:
    - sequence
    meaning: the lay-down's goals before the final one ('+' joins the stages)
  - name: carried_overshoot
    where: env
    choices: []
    low: 0.8
    high: 1.6
    log: false
    when:
    - sequence
    meaning: how far beyond the goal the carried goal holds the edge (cloth lengths)
  - name: over_height
    where: env
    choices: []
    low: 0.01
    high: 0.04
    log: false
    when:
    - sequence
    meaning: the fold's held edge above the table at its 'over' goal (metres)
  kmeans_dims: 64
  validation_seeds:
  - 500
  - 501
  - 502
  - 503
  - 504
  - 505
  - 506
  - 507
  - 508
  - 509
  - 510
  - 511
  - 512
  - 513
  - 514
  - 515
  - 516
  - 517
  - 518
  - 519
  dictionary_seeds:
  - 0
  - 1
  conditions:
  - name: default
  settings:
    trials: 60
    timeout_min: 24.0
    seed: 0
    startup_trials: 5
    validation_seeds:
    - 500
    - 501
    - 502
    - 503
    - 504
    - 505
    - 506
    - 507
    - 508
    - 509
    - 510
    - 511
    - 512
    - 513
    - 514
    - 515
    - 516
    - 517
    - 518
    - 519
    batch: 5
    dictionary_seeds:
    - 0
    - 1
    held_out:
    - 2000
    - 2001
    - 2002
    - 2003
    - 2004
    - 2005
    - 2006
    - 2007
    - 2008
    - 2009
    - 2010
    - 2011
    - 2012
    - 2013
    - 2014
    - 2015
    - 2016
    - 2017
    - 2018
    - 2019
    max_steps: null
  backend:
    backend: local
    workers: 2
    ray_address: null
  trials:
  - number: 0
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.6088438751830741
      stall_speed: 0.28209609483742254
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5828946737862113
    value: -0.0016362829226691637
  - number: 1
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 2.7712598411120055
      hold_converged: true
    value: 0.02677817725824494
  - number: 2
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 7.7462354440797085
      hold_converged: true
    value: 0.17884250092922865
  - number: 3
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 0.6526555230997048
      stall_speed: 0.9678926361648823
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 0.8313502338034566
    value: 0.02694557352780537
  - number: 4
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 1.2093868604306208
      hold_converged: false
    value: 0.20452859472563786
  - number: 5
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 100
      gain: 1.2086806530564858
      hold_converged: false
    value: 0.051933101758814285
  - number: 6
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 3.8133486380601647
      hold_converged: false
    value: 0.22877029433928203
  - number: 7
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 3.379800593746034
      stall_speed: 0.2611606337208942
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.1438251656165626
    value: 0.17998024415767136
  - number: 8
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 5.621486096870739
      hold_converged: false
    value: 0.127390759329896
  - number: 9
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 4.997838489202225
      hold_converged: false
    value: 0.10232103293358039
  - number: 10
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 1.3285725851705137
      hold_converged: false
    value: 0.2554451610463508
  - number: 11
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.5683215567392415
      hold_converged: false
    value: 0.23043828090053411
  - number: 12
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.427696262718809
      hold_converged: false
    value: 0.2051647075754106
  - number: 13
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.5937337266535986
      hold_converged: false
    value: 0.2547850300120059
  - number: 14
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 1.549865021643742
      hold_converged: false
    value: 0.17909353829999677
  - number: 15
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 1.0508821877864827
      stall_speed: 0.7064861823322541
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.5974320153220292
    value: 0.1
  - number: 16
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 1.004697510200773
      hold_converged: true
    value: 0.2292375470598973
  - number: 17
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.5342431771290085
      hold_converged: false
    value: 0.2549282870465615
  - number: 18
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.0348376030174968
      hold_converged: false
    value: 0.20414826165485558
  - number: 19
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.5748656543805478
      hold_converged: true
    value: 0.2549047218810389
  - number: 20
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 1.2407746649802143
      hold_converged: true
    value: 0.3
  - number: 21
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.557240491947896
      hold_converged: false
    value: 0.2549068515114262
  - number: 22
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.9029764684094885
      hold_converged: false
    value: 0.2
  - number: 23
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 0.727354672721759
      hold_converged: false
    value: 0.20454691835779085
  - number: 24
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 0.7072845679284552
      hold_converged: false
    value: 0.10425356897770519
  - number: 25
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 0.5589976269571942
      hold_converged: false
    value: 0.25490392106447
  - number: 26
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.3332645973525956
      hold_converged: false
    value: 0.20523198856460761
  - number: 27
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.6980459113297172
      stall_speed: 0.5050528767967526
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.2145963368558237
    value: 0.0
  - number: 28
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 4.721186219435308
      hold_converged: true
    value: 0.1
  - number: 29
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 0.7015255262293911
      hold_converged: false
    value: 0.12845829871481973
  - number: 30
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 100
      gain: 1.48538796533158
      stall_speed: 0.42412627840499917
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 0.825248695201731
    value: 0.1
  - number: 31
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.5537104852945979
      hold_converged: true
    value: 0.25491714114790737
  - number: 32
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.7913685970114194
      hold_converged: true
    value: 0.1797000020936109
  - number: 33
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 1.8820070066890486
      hold_converged: false
    value: 0.23036332318256106
  - number: 34
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.8482017932071725
      hold_converged: false
    value: 0.20441548400475656
  - number: 35
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.1704437388313311
      hold_converged: true
    value: 0.154430797843874
  - number: 36
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 0.6412671065459923
      stall_speed: 0.44436536102480473
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.29791158688426
    value: 0.0
  - number: 37
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.7528119565652205
      hold_converged: false
    value: 0.25544919063205007
  - number: 38
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.7163841431106809
      hold_converged: false
    value: 0.2554946332119767
  - number: 39
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.767008611037136
      hold_converged: false
    value: 0.255487805942621
  - number: 40
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.8415585250779233
      hold_converged: false
    value: 0.2554765209834066
  - number: 41
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.9227812447700046
      hold_converged: false
    value: 0.25538245418021904
  - number: 42
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.6707139007855707
      hold_converged: false
    value: 0.25551050207727644
  - number: 43
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.7081405226567308
      hold_converged: false
    value: 0.25548402923993185
  - number: 44
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 0.5287951334541736
      hold_converged: false
    value: 0.23052894467238177
  - number: 45
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.6344653590623719
      hold_converged: false
    value: 0.2555160505391039
  - number: 46
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.6867134579591193
      hold_converged: true
    value: 0.2554983531340779
  - number: 47
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.5917935472060809
      hold_converged: true
    value: 0.23053633362368292
  - number: 48
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.9159582275102389
      hold_converged: false
    value: 0.4
  - number: 49
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 500
      gain: 0.5486724742798247
      hold_converged: false
    value: 0.3
  - number: 50
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 100
      gain: 0.639914241012436
      hold_converged: false
    value: 0.3
  chosen:
    number: 45
    value: 0.2555160505391039
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.6344653590623719
      hold_converged: false
    latency_median_ms: 2.61055
  held_out:
    seeds: 2000-2019
    success_rate: 0.05
    normalized_performance: 0.4717244794600262
  package_version: 0.3.0
