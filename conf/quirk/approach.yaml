# @package _global_
# Edge's protocol with VGN's approach: the hand stops at the first contact instead of driving on to the grasp.
tag: VGN's approach (stops at a contact)
sim:
  protocol:
    approach: stop
