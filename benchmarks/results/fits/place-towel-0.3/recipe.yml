format: cloth_servo_suite.recipe/1
tasks:
  ClothPlace-v0:
    method: how
    goal_mode: sequence
    camera: wide
    env:
      intermediate_goals:
      - lifted
      - carried
      carried_overshoot: 1.5038263910625351
    dictionary:
      kmeans_dims: 64
      seeds: 0-59
      pairs: final
      n_pairs: 5000
      n_words: 500
    params:
      gain: 3.2359065101546207
      stall_speed: 0.4537818725752189
      hold_converged: false
provenance:
  task: ClothPlace-v0
  task_env:
    cloth_size: 0.3
    material: towel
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
    timeout_min: 36.0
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
      stall_speed: 0.2996578138516609
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5828946737862113
    value: -0.000854747739850914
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
    value: 0.07479661805459822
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
    value: 0.1026084355236495
  - number: 3
    state: FAIL
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 0.6526555230997048
      stall_speed: 1.9044552586001469
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 0.8313502338034566
    value: null
  - number: 4
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 0.7875093543487602
      hold_converged: false
    value: 0.053506513090077576
  - number: 5
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 5000
      n_words: 100
      gain: 6.728506615433942
      hold_converged: false
    value: -0.0036900819756455336
  - number: 6
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 1.0119064985261776
      hold_converged: true
    value: 0.1800516220328541
  - number: 7
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.7927361752227189
      hold_converged: true
    value: 0.1550223365941443
  - number: 8
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 100
      gain: 1.0394098684118294
      hold_converged: true
    value: 0.10166238042880506
  - number: 9
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 2.4397276261243324
      hold_converged: true
    value: 0.17952758729573656
  - number: 10
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 2.014608332046492
      hold_converged: false
    value: 0.1
  - number: 11
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 1.4532883200001858
      hold_converged: true
    value: 0.18013510612532382
  - number: 12
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 1.471400691607043
      stall_speed: 0.9406891720992039
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 0.8236614462169742
    value: 0.2
  - number: 13
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.737694713257098
      hold_converged: true
    value: 0.23053982485097016
  - number: 14
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.208347367305139
      hold_converged: true
    value: 0.2553394232732174
  - number: 15
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.5877807265746249
      hold_converged: false
    value: 0.20554172410158641
  - number: 16
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.541935791696085
      hold_converged: true
    value: 0.22989468922534598
  - number: 17
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.7028435787467271
      hold_converged: true
    value: 0.12956603171790212
  - number: 18
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 0.586957735054407
      stall_speed: 0.2513892372338253
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.1771827832122272
    value: 0.0
  - number: 19
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.806873751212332
      hold_converged: true
    value: 0.23051967096173068
  - number: 20
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.963820404952628
      hold_converged: true
    value: 0.3
  - number: 21
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 0.5308193923451251
      hold_converged: true
    value: 0.20556768845436824
  - number: 22
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.8907268605519587
      hold_converged: true
    value: 0.2555252728344734
  - number: 23
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 1.6433931391487226
      hold_converged: true
    value: 0.1285497051684682
  - number: 24
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 500
      gain: 0.5558056160765973
      hold_converged: true
    value: 0.2
  - number: 25
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.0415797945032539
      hold_converged: true
    value: 0.2554839007428634
  - number: 26
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 1.2131510479214545
      hold_converged: true
    value: 0.1
  - number: 27
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.9339649199984876
      stall_speed: 0.7247633936217711
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5894484362028054
    value: 0.4312023494023244
  - number: 28
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.6210095065637637
      stall_speed: 0.8442269620062146
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5795072107784798
    value: 0.3300123865785661
  - number: 29
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.8219414424483933
      stall_speed: 0.806007418634244
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5879700091840476
    value: 0.2274612919433841
  - number: 30
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.0140064085877338
      stall_speed: 0.6357206869184304
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4455849907069074
    value: 0.2
  - number: 31
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.832358000982033
      stall_speed: 0.563902371135336
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.380625499871879
    value: 0.5065072728123127
  - number: 32
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.7651994980374703
      stall_speed: 0.5514868561233143
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.351613348009774
    value: 0.43103127086645493
  - number: 33
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.764685201000437
      stall_speed: 0.5606314495168452
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3443497798791926
    value: 0.40607229257072003
  - number: 34
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 4.043969244732576
      stall_speed: 0.52629478288416
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3208473056274572
    value: 0.2
  - number: 35
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 3.158836311632895
      stall_speed: 0.5224383161750898
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3043375707924807
    value: 0.2775339737769139
  - number: 36
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 1.2863324716769735
      stall_speed: 0.5580730297901845
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3105656459335555
    value: 0.25574621584833773
  - number: 37
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 0.8505248313035227
      stall_speed: 0.42162734389493467
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4004999587119988
    value: 0.0
  - number: 38
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 1.4277315394028356
      stall_speed: 0.671068295036533
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.1409216654839778
    value: 0.0
  - number: 39
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.2299641946383035
      stall_speed: 0.42450380174646013
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4112291435754944
    value: 0.5828241841700285
  - number: 40
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.5156193356032577
      stall_speed: 0.40633681212463135
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4830862995870167
    value: 0.607613000862438
  - number: 41
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.90805429539705
      stall_speed: 0.39859838711283224
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.478868342094985
    value: 0.5319085078317137
  - number: 42
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.161827603938682
      stall_speed: 0.38603645521856506
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4846933018068103
    value: 0.5826574665583717
  - number: 43
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.4443680217086157
      stall_speed: 0.39163393735582813
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4699267749532974
    value: 0.6071651547376851
  - number: 44
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.790208445600172
      stall_speed: 0.39339961788746264
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4751671174421896
    value: 0.6073199562282026
  - number: 45
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 500
      gain: 2.8306262391116874
      stall_speed: 0.3964401650411282
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.471734750101616
    value: 0.5323460238017889
  - number: 46
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 3.617199105323234
      stall_speed: 0.36148826444127213
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4744204664281775
    value: 0.40573894866029375
  - number: 47
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.4701378511862875
      stall_speed: 0.454016607118372
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5001352571458773
    value: 0.6078745086599489
  - number: 48
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.910068247850783
      hold_converged: true
    value: 0.20519072607893535
  - number: 49
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 1.3360918122724177
      stall_speed: 0.46149122368949674
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5224505446288916
    value: 0.40644447566243125
  - number: 50
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.3952368128516364
      stall_speed: 0.33331718024923956
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4156076429823192
    value: 0.1
  - number: 51
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.2359065101546207
      stall_speed: 0.4537818725752189
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5038263910625351
    value: 0.6579049330617434
  - number: 52
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.5054782832980154
      stall_speed: 0.4596384476683431
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5229885146257578
    value: 0.6326678441952384
  - number: 53
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 4.053438348158627
      stall_speed: 0.4670913163309492
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5234315328538914
    value: 0.6325848834430586
  - number: 54
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 6.272440239529282
      stall_speed: 0.4697286094514774
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5303537836436638
    value: 0.532272182626315
  - number: 55
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 3.373233268865295
      stall_speed: 0.4673248438632267
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5246469978087056
    value: 0.5325635342758894
  - number: 56
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 3.5156765067325217
      stall_speed: 0.4611421435231202
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.5319610879709487
    value: 0.0
  - number: 57
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 4.98689215158946
      stall_speed: 0.3394206095635368
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5459414742291082
    value: 0.35452898552712825
  - number: 58
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.3977227416387326
      stall_speed: 0.49401432240242477
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5145170270394954
    value: 0.6074563830838696
  - number: 59
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 3.6181823433543485
      stall_speed: 0.4946301029501989
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.54017627253654
    value: 0.0
  - number: 60
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 3.971448269250036
      stall_speed: 0.43426820767625984
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.5953653820460736
    value: 0.2
  chosen:
    number: 51
    value: 0.6579049330617434
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.2359065101546207
      stall_speed: 0.4537818725752189
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5038263910625351
    latency_median_ms: 2.3268500000000003
  held_out:
    seeds: 2000-2019
    success_rate: 0.4
    normalized_performance: 0.7348839798711004
  package_version: 0.3.0
